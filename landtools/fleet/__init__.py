"""Fleet replay: many PX4 logs through the offline harness, in parallel, resumable, compared
between two detectors, reported as HTML (docs/replay.md, "Fleet replay")."""
