#!/usr/bin/env python3
"""Sheets for marking where dlib's landmarks are visibly wrong (tests/data/megamind_*.landmarks.json,
"untrusted_landmarks"): per feature, each frame as a pair, the crop bare and the crop with dlib's
points alone (no tracker's, so that what is marked does not lean on what the tracker did).

  python3 tools/landmarks/review_sheets.py VIDEO LANDMARKS.json OUT_DIR

Needs python3-opencv and python3-numpy (Debian); not part of rotowarp or its tests.
"""
import json
import os
import sys

import cv2
import numpy as np

FEATURES = {
    'mouth': (list(range(48, 68)), [list(range(48, 60)) + [48], list(range(60, 68)) + [60]]),
    'browseyes': (list(range(17, 27)) + list(range(36, 48)),
                  [list(range(17, 22)), list(range(22, 27)), list(range(36, 42)) + [36], list(range(42, 48)) + [42]]),
    'nose': (list(range(27, 36)), [list(range(27, 31)), list(range(31, 36))]),
    # The mid inner lips alone, close: at the mouth's scale a 3-4 px slip of 62 or 66 onto the teeth or
    # into the dark inside does not show, and the mouth opening's r is made of those two points.
    'innerlips': ([62, 66], []),
}
CLOSE = 0.28  # half a close crop's side, in inter-ocular distances
SIDE = 260  # px of a crop
PER_SHEET = 6


def main(video, landmarks, out_dir):
    lm = json.load(open(landmarks))
    first, last = lm['first'], lm['last']
    points = {f['index']: np.array(f['points'], float) for f in lm['frames']}
    cap = cv2.VideoCapture(video)
    frames, i = {}, 0
    while True:
        ok, f = cap.read()
        if not ok:
            break
        if first <= i <= last:
            frames[i] = f
        i += 1
    os.makedirs(out_dir, exist_ok=True)
    stem = os.path.basename(landmarks).split('.')[0]
    for name, (ids, lines) in FEATURES.items():
        pairs = []
        for k in range(first, last + 1):
            p = points[k]
            q = p[ids]
            centre = (q.min(0) + q.max(0)) / 2
            r = (q.max(0) - q.min(0)).max() * 0.8  # the feature and some of what is around it
            if not lines:
                r = CLOSE * np.linalg.norm(p[36] - p[45])
            s = SIDE / (2 * r)
            x0, y0 = centre - r
            warp = np.array([[s, 0, -x0 * s], [0, s, -y0 * s]])
            bare = cv2.warpAffine(frames[k], warp, (SIDE, SIDE), flags=cv2.INTER_CUBIC)
            drawn = bare.copy()
            for g in lines:
                cv2.polylines(drawn, [np.round((p[g] - [x0, y0]) * s).astype(np.int32)], False, (0, 255, 0), 1)
            for j in ids:
                cv2.circle(drawn, tuple(int(v) for v in np.round((p[j] - [x0, y0]) * s)), 2, (0, 0, 255), -1)
            cv2.putText(bare, 'frame %d' % k, (4, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 255, 255), 1)
            pairs.append(np.hstack([bare, drawn, np.zeros((SIDE, 10, 3), np.uint8)]))
        for n0 in range(0, len(pairs), PER_SHEET):
            chunk = pairs[n0:n0 + PER_SHEET]
            while len(chunk) % 2:
                chunk.append(np.zeros_like(pairs[0]))
            sheet = np.vstack([np.hstack(chunk[j:j + 2]) for j in range(0, len(chunk), 2)])
            a = first + n0
            cv2.imwrite(os.path.join(out_dir, '%s_%s_%03d-%03d.png' % (stem, name, a, min(last, a + PER_SHEET - 1))),
                        sheet)


if __name__ == '__main__':
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])
