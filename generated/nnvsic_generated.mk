# nnvsic generated file: DO NOT EDIT, regenerate with `make generate`.
# file:      nnvsic_generated.mk (generated sources and headers, for the runtime's Makefile)
# made by:   template templates/nnvsic_generated.mk.j2
# generator: nnvsic 0.1.0 (CasADi 3.8.2, Pinocchio 4.1.0, Jinja2 3.1.6)
# model:     scene 'default' from default.toml
# digest:    sha256(config, URDFs) = 52503e6bde6a5dd75d3957c9726b6a5f0a710aad46a6a2a6784238915ccd759e

# Generated sources and headers, included by runtime/Makefile.
NNVSIC_GENERATED_SRCS := nnvsic_casadi.c nnvsic_params.c
NNVSIC_GENERATED_SRCS_F32 := nnvsic_casadi_f32.c nnvsic_params.c
NNVSIC_GENERATED_HDRS := nnvsic_casadi.h nnvsic_model.h
