# The `rotordem` executable: CLI (simulate, sweep, modes, validate) and `rotordem serve`.
