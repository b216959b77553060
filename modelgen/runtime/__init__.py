"""Python binding of the compiled C library (ctypes), and its build for any generated tree."""
