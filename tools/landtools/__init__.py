"""Engineer tools around landd: landmon (live monitor), landplot (log to PNG timeline) and
landparam (the CAN parameter protocol). Frames are decoded with cantools from the generated
gen/landd.dbc; the names of states, conditions, input groups and parameters come from spec/."""
