"""Risk: fragility integrated over a site's hazard curve, the PEER framework's last step and
OpenQuake's ``classical_damage``: annual rates of each limit state, return periods, probabilities
over a span of years, damage-state probabilities and where the rate comes from."""
