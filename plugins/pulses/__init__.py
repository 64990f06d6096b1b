"""Built-in idealised pulses of the paper's Fig. 1."""
