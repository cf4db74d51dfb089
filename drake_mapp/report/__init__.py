"""The files of a run: plan.json, the PDDL files, the schedule and the figures (:mod:`~drake_mapp.report.files`);
with a map frame, plan.geojson (:mod:`~drake_mapp.report.geojson`) and QGroundControl plans
(:mod:`~drake_mapp.report.qgc`), both from the flights in lon/lat (:mod:`~drake_mapp.report.georef`). The figures:
which ones and what each is drawn from (:mod:`~drake_mapp.report.figures`), drawn in a helper process
(:mod:`~drake_mapp.report.drawing`) or here (:mod:`~drake_mapp.report.png`).

Reads results; computes nothing but their sampling and projection."""
