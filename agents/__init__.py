"""Controllers for MonopileCMG: the thesis' PD, the passive gimbal, and trained agents."""
