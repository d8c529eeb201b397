"""Case files, the runner, sweeps and the named verifications."""
