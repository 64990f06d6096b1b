"""Surrogates: the contract (which excitations a surrogate answers) and predict(), and the record
surrogate's input features."""
