"""Figures of every stage: geometry.py (Figs. 1a, 3-5), paths.py (smooth paths, Figs. 7-9), schedule.py (Gantt
and battery), mission.py (Fig. 1a with the flown paths)."""
