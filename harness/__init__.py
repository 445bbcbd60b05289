"""The mission harness: whole missions in-process or over DDS, campaigns of them,
their recordings and reports, judged against the simulator's ground truth."""
