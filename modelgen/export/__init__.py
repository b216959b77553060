"""Code export: CasADi C code generation and Jinja2-rendered C glue into ``generated/``."""
