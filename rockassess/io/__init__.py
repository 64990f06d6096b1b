"""Records in and out: reading any accelerogram into Records and Motions (in g, with provenance),
processing and intensity measures, elastic response spectra, synthetic example records."""
