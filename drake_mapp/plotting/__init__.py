"""Figures of every stage: geometry.py (Figs. 1a, 3-5), schedule.py (Gantt and battery), mission.py (Fig. 1a with paths)."""
