"""Reads a dataset's TFRecord export with TensorFlow's own tf.data and the Object Detection API's
feature keys, decodes every image and checks each example against the COCO export of the same
split: image size, box count, classes and normalised corners. Prints one line per split.

Usage: python3 datasets/check_tfrecord.py DATASET_DIR   (needs tensorflow or tensorflow-cpu)
"""

import json
import sys
from pathlib import Path

import tensorflow as tf

FEATURES = {
    "image/height": tf.io.FixedLenFeature([], tf.int64),
    "image/width": tf.io.FixedLenFeature([], tf.int64),
    "image/filename": tf.io.FixedLenFeature([], tf.string),
    "image/source_id": tf.io.FixedLenFeature([], tf.string),
    "image/encoded": tf.io.FixedLenFeature([], tf.string),
    "image/format": tf.io.FixedLenFeature([], tf.string),
    "image/object/bbox/xmin": tf.io.VarLenFeature(tf.float32),
    "image/object/bbox/xmax": tf.io.VarLenFeature(tf.float32),
    "image/object/bbox/ymin": tf.io.VarLenFeature(tf.float32),
    "image/object/bbox/ymax": tf.io.VarLenFeature(tf.float32),
    "image/object/class/text": tf.io.VarLenFeature(tf.string),
    "image/object/class/label": tf.io.VarLenFeature(tf.int64),
    "image/object/difficult": tf.io.VarLenFeature(tf.int64),
}


def coco_boxes(coco_file):
    """Per image file name: its size and its annotations' (category, x, y, w, h, ignore)."""
    coco = json.loads(Path(coco_file).read_text())
    images = {i["id"]: i for i in coco["images"]}
    out = {i["file_name"].split("/")[-1]: (i["width"], i["height"], []) for i in coco["images"]}
    for a in coco["annotations"]:
        image = images[a["image_id"]]
        out[image["file_name"].split("/")[-1]][2].append(
            (a["category_id"], *a["bbox"], a.get("ignore", 0)))
    return out


def check_split(dataset, split):
    record = dataset / "tfrecord" / f"{split}.tfrecord"
    expected = coco_boxes(dataset / "coco" / f"{split}.json")
    examples = objects = 0
    for raw in tf.data.TFRecordDataset(str(record)):
        ex = tf.io.parse_single_example(raw, FEATURES)
        name = ex["image/filename"].numpy().decode().split("/")[-1]
        width, height, boxes = expected.pop(name)
        image = tf.io.decode_png(ex["image/encoded"], channels=3)
        assert tuple(image.shape) == (height, width, 3), (name, image.shape)
        assert (int(ex["image/width"]), int(ex["image/height"])) == (width, height), name
        sparse = {k: tf.sparse.to_dense(v).numpy() for k, v in ex.items()
                  if isinstance(v, tf.sparse.SparseTensor)}
        labels = sparse["image/object/class/label"]
        assert len(labels) == len(boxes), (name, len(labels), len(boxes))
        got = sorted(zip(sparse["image/object/bbox/xmin"] * width,
                         sparse["image/object/bbox/ymin"] * height,
                         sparse["image/object/bbox/xmax"] * width,
                         sparse["image/object/bbox/ymax"] * height,
                         labels, sparse["image/object/difficult"]))
        want = sorted((x, y, x + w, y + h, c, int(bool(ig))) for c, x, y, w, h, ig in boxes)
        for g, e in zip(got, want):
            assert all(abs(a - b) < 0.01 for a, b in zip(g[:4], e[:4])), (name, g, e)
            assert g[4:] == e[4:], (name, g, e)
        examples += 1
        objects += len(labels)
    assert not expected, f"{split}: {len(expected)} COCO images missing from the TFRecord"
    print(f"{split}: {examples} examples, {objects} objects read by tf.data "
          f"(TensorFlow {tf.__version__}); sizes, boxes, classes and ignore flags match COCO")


def main():
    dataset = Path(sys.argv[1])
    for split in ("train", "val", "test"):
        if (dataset / "tfrecord" / f"{split}.tfrecord").exists():
            check_split(dataset, split)


if __name__ == "__main__":
    main()
