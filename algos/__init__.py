"""dpig-repro: a reproduction of "Deterministic Policy Imitation Gradient Algorithm" (DPIG)."""
