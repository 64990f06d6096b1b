"""Built-in rockassess plugins (pulses, solvers), registered through entry points like any third party's."""
