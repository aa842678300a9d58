"""Checks the twin's running of an Ultralytics YOLO export against Ultralytics' own: runs the model
with Ultralytics' predictor on a dataset split's images and matches its boxes with those of
`vswarm-twin dataset eval DIR --model MODEL --split SPLIT` (DIR/eval/detections.json). Each of
Ultralytics' best TOP boxes per image (score at least MIN_SCORE) must have a twin box of the same
class within IoU 0.95 and 0.01 in score. Prints one JSON object; exits 1 if a box is unmatched.

Usage: python3 datasets/compare_ultralytics.py DIR MODEL IMGSZ [SPLIT] [TOP] [MIN_SCORE]
(needs ultralytics, and ai-edge-litert for a .tflite model)
"""

import json
import sys
from pathlib import Path

from ultralytics import YOLO


def iou(a, b):
    """Intersection over union of two corner boxes (x1, y1, x2, y2)."""
    w = max(0.0, min(a[2], b[2]) - max(a[0], b[0]))
    h = max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
    inter = w * h
    union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return inter / union if union > 0 else 0.0


def main():
    dataset, model, size = Path(sys.argv[1]), sys.argv[2], int(sys.argv[3])
    split = sys.argv[4] if len(sys.argv) > 4 else "test"
    top = int(sys.argv[5]) if len(sys.argv) > 5 else 10
    min_score = float(sys.argv[6]) if len(sys.argv) > 6 else 0.0
    coco = json.loads((dataset / "coco" / f"{split}.json").read_text())
    ours = {}
    for d in json.loads((dataset / "eval" / "detections.json").read_text()):
        x, y, w, h = d["bbox"]
        ours.setdefault(d["image_id"], []).append(
            (d["category_id"] - 1, (x, y, x + w, y + h), d["score"]))
    yolo = YOLO(model, task="detect")
    compared = matched = 0
    worst_score = worst_iou = None
    for image in coco["images"]:
        path = dataset / "images" / image["file_name"]
        result = yolo.predict(str(path), conf=0.001, iou=0.7, max_det=300, verbose=False,
                              imgsz=size)[0]
        boxes = sorted(zip(result.boxes.cls.tolist(), result.boxes.xyxy.tolist(),
                           result.boxes.conf.tolist()), key=lambda b: -b[2])
        for cls, xyxy, score in [b for b in boxes if b[2] >= min_score][:top]:
            compared += 1
            best = max(((iou(xyxy, o[1]), abs(score - o[2])) for o in ours.get(image["id"], [])
                        if o[0] == int(cls)), default=(0.0, 1.0), key=lambda m: (m[0], -m[1]))
            if best[0] >= 0.95 and best[1] <= 0.01:
                matched += 1
            worst_iou = best[0] if worst_iou is None else min(worst_iou, best[0])
            worst_score = best[1] if worst_score is None else max(worst_score, best[1])
    print(json.dumps({"images": len(coco["images"]), "compared": compared, "matched": matched,
                      "worst_iou": worst_iou, "worst_score_difference": worst_score}))
    sys.exit(0 if matched == compared else 1)


if __name__ == "__main__":
    main()
