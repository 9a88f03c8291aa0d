# Applied by `footfall walk --realtime` after the robot preset and before any --config / --set.
# On the wall clock this machine's perception fuses about one camera frame in five (the
# simulator renders each pair on the same cores), and two things the camera rate otherwise
# hides then decide the walk (docs/results/walking.md, "Sparse frames"):
#  - the ramp that the band behind a rim fuses into the occlusion shadow beyond it is carved
#    away by the near views only slowly, so the first centimetres of a lower top stay lost and
#    a step across a gap falls out of reach: the rim band limit keeps that ramp out;
#  - the state estimate drifts about 1 cm per touchdown, also while marking time, and fewer
#    frames average less of it away: tracking the camera against the model (Eq. 1) places
#    terrain fused steps ago where the camera now sees it.
autonomy:
  realtime: true
fusion:
  rim_behind_factor: 1.0
  tracking:
    closed_loop: true
