"""The vehicles over the passages: the traffic of a run, one vehicle type per block (:mod:`.traffic`).

It may import :mod:`railrough.components.config`; the wheelset dynamics that respond to the contact's
forces belong here too.
"""
