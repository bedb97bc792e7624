"""Configuration: what a scenario may say and what it means, checked before any work.

The declarations of every physics parameter and run setting (:mod:`.parameter_table`) and of every signal
that crosses an FMU boundary (:mod:`.signal_table`); the checked parameter records (:mod:`.parameters`); the
one TOML reader, merge and check of a scenario (:mod:`.scenario`); profile and timetable files
(:mod:`.tables`); the layout of a track cell of several bays (:mod:`.cell`) and what its moving loads will
cost (:mod:`.cell_cost`).  The bottom of the floor: it imports only :mod:`railrough.errors` and
:mod:`railrough.components.data` (and numpy for a cell), and every other package may import it.
"""
