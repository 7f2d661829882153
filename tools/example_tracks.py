"""Write data/example/larva_keypoints.csv: a top camera's view of the bundled larva (10 midline
keypoints, snout first, at 2500 frames per second, 10 um per pixel, image y pointing down), the
tracker file the README's "your own trial" follows. Run from the repository's root."""

from pathlib import Path

import numpy as np
import pandas as pd

from fishbeam.validation.reference.larva import LarvaTrial

FPS, SCALE, KEYPOINTS = 2500.0, 1e-5, 10


def main(out=Path("data/example/larva_keypoints.csv")):
    larva = LarvaTrial()
    t = np.arange(int(round(larva.cycles * FPS / larva.frequency)) + 1) / FPS
    s = np.linspace(0.0, larva.length, KEYPOINTS)
    xy = np.stack([larva.shape(ti, s) for ti in t])  # the swimming plane, seen from above [m]
    px = xy / SCALE
    px[..., 0] += 800.0  # into the image
    px[..., 1] = 300.0 - px[..., 1]  # image rows grow downwards
    cols = {"frame": np.arange(t.size)}
    for j in range(KEYPOINTS):
        name = "snout" if j == 0 else "tail" if j == KEYPOINTS - 1 else f"k{j}"
        cols[f"{name}_x"], cols[f"{name}_y"] = np.round(px[:, j, 0], 2), np.round(px[:, j, 1], 2)
    out.parent.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(cols).to_csv(out, index=False)
    print(f"wrote {out}: {t.size} frames, {KEYPOINTS} keypoints")


if __name__ == "__main__":
    main()
