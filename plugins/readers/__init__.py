"""Built-in record readers: PEER AT2, obspy waveform formats, CSV/text."""
