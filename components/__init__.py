"""railrough physics: track dynamics, rolling contact and wear (numpy/scipy only)."""
