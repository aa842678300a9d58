"""Trains Ultralytics YOLO (YOLOv8n, from scratch) on a dataset's YOLO export and exports it to
TFLite through litert-torch, the recipe of datasets/train.md. Prints the exported model's path as
its last line.

Ultralytics trains on the CPU with one thread fewer than the machine has cores; this uses them
all (on 2 cores, twice as fast).

Usage: python3 datasets/train_yolo.py DATA_YAML OUT_DIR [IMGSZ] [EPOCHS] [BATCH]
(needs ultralytics, litert-torch and ai-edge-litert; datasets/train.md pins their versions)
"""

import os
import sys

import ultralytics.utils.torch_utils as torch_utils
from ultralytics import YOLO


def main():
    data, out = sys.argv[1], sys.argv[2]
    imgsz = int(sys.argv[3]) if len(sys.argv) > 3 else 320
    epochs = int(sys.argv[4]) if len(sys.argv) > 4 else 6
    batch = int(sys.argv[5]) if len(sys.argv) > 5 else 32
    torch_utils.NUM_THREADS = os.cpu_count() or 1
    model = YOLO("yolov8n.yaml", task="detect")
    model.train(data=data, imgsz=imgsz, epochs=epochs, batch=batch, device="cpu",
                pretrained=False, plots=False, amp=False, seed=0, deterministic=True,
                project=out, name="yolo_n", exist_ok=True)
    print(model.export(format="litert", imgsz=imgsz))


if __name__ == "__main__":
    main()
