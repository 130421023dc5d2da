"""kinefit: 3D human keypoint sequences to joint-angle trajectories of an MJCF humanoid.

    import numpy as np, kinefit
    keypoints = np.load("swing_h36m17.npy")           # (F, 17, 3), camera axes: y down
    result = kinefit.fit(keypoints, up="-y", fps=30)  # the humanoid, the sequence mode
    result.qpos                                        # (F, nq), MuJoCo's qpos order
    result.physics["checks"]                           # floor, self-penetration, skating, ...

Every function takes the CLI's option values (`kinefit fit --help`) and raises kinefit.Error, a
ValueError, with the CLI's message for bad input. The model files ("mjcf/humanoid.xml",
"mjcf/scene.xml") and layouts ("h36m17", "coco17", "body25") are found from any folder.
"""

from ._kinefit import (  # noqa: F401
    Error,
    FitResult,
    Joint,
    Keypoints,
    Model,
    Validation,
    __version__,
    fit,
    read_keypoints,
    validate,
)

__all__ = ["Error", "FitResult", "Joint", "Keypoints", "Model", "Validation", "fit", "read_keypoints", "validate"]
