"""The co-simulation master, system description, results and the ``railrough`` CLI."""
