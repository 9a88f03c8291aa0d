# The simulated closed loop: binds the simulator, stereo, fusion, terrain and planning to the
# walking loop's interfaces, and writes a walk's output folder.
footfall_add_module(closedloop DEPENDS core sim stereo fusion terrain planning autonomy io eval report)
