# theory/: pure kinetic theory (SPEC §3–§5). No I/O, no randomness, no simulation code.
granval_module(NAME granval_theory DIR . LIBS Eigen3::Eigen GSL::gsl)
