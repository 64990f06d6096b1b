"""Training the surrogates (torch, extra 'train'): exact-labelled data, the stochastic ground-
motion models, rocknet and recordnet, their cards."""
