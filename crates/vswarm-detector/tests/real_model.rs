//! The shared detector model runs through the onboard pipeline in both runtimes, its outputs fit
//! their buffers, and bad model files are refused.

use std::path::{Path, PathBuf};

use image::RgbImage;
use vswarm_detector::{Detector, DetectorOptions, DetectorPool, Element, Kernels, Runtime};
use vswarm_spec::models::models_for_test;

const MODEL: &str = "thymio_ssd_fpnlite320_unwarped_uint8.tflite";

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

fn frame(seed: u32) -> RgbImage {
    RgbImage::from_fn(320, 200, |x, y| {
        let v = ((x * 7 + y * 13 + seed * 31) % 97) as u8;
        image::Rgb([90 + v, 90 + v / 2, 80 + v / 3])
    })
}

const RUNTIMES: [Runtime; 2] = [Runtime::Litert, Runtime::Tflitec];

fn options(runtime: Runtime) -> DetectorOptions {
    DetectorOptions {
        runtime,
        ..DetectorOptions::default()
    }
}

#[test]
#[cfg_attr(
    models_missing,
    ignore = "needs the shared model data: ../shared/models or VSWARM_MODELS"
)]
fn the_model_decodes_to_valid_detections_deterministically_in_any_pool() {
    let Some(dir) = models_for_test(root(), MODEL, "detector") else {
        return;
    };
    let frames: Vec<RgbImage> = (0..4).map(frame).collect();
    let refs: Vec<&RgbImage> = frames.iter().collect();
    for runtime in RUNTIMES {
        let mut detector = Detector::load(&dir.join(MODEL), &options(runtime)).unwrap();
        assert_eq!(detector.input_size(), 320);
        let sequential: Vec<_> = frames.iter().map(|f| detector.detect(f).unwrap()).collect();
        for detections in &sequential {
            // Every one of the model's 10 slots is decoded, so the checks below see boxes.
            assert_eq!(detections.len(), 10, "{runtime}");
            for d in detections {
                assert!((0.0..=1.0).contains(&d.score), "{runtime}: {d:?}");
                assert!(d.class <= 1, "{runtime}: {d:?}");
                assert!(
                    d.xmin <= d.xmax + 1e-6 && d.ymin <= d.ymax + 1e-6,
                    "{runtime}: {d:?}"
                );
            }
            assert!(detections.windows(2).all(|w| w[0].score >= w[1].score));
        }
        for workers in [1, 2, 3] {
            let pool = DetectorPool::load(&dir.join(MODEL), &options(runtime), workers).unwrap();
            assert_eq!(
                pool.detect_all(&refs).unwrap(),
                sequential,
                "{runtime} x{workers}"
            );
        }
    }
}

#[test]
#[cfg_attr(
    models_missing,
    ignore = "needs the shared model data: ../shared/models or VSWARM_MODELS"
)]
fn litert_gives_the_same_detections_on_one_thread_and_on_two() {
    let Some(dir) = models_for_test(root(), MODEL, "detector") else {
        return;
    };
    let frames: Vec<RgbImage> = (0..3).map(frame).collect();
    let run = |threads| {
        let options = DetectorOptions {
            threads,
            ..DetectorOptions::default()
        };
        let mut detector = Detector::load(&dir.join(MODEL), &options).unwrap();
        frames
            .iter()
            .map(|f| detector.detect(f).unwrap())
            .collect::<Vec<_>>()
    };
    assert_eq!(run(1), run(2));
}

/// LiteRT's post-processing outputs are declared with shape `[]`: buffers sized from that would
/// be 1 byte and overrun. Every buffer must hold the compiled layout the decoding reads: 40 bytes
/// of boxes, 10 of scores and of classes, 1 of count.
#[test]
#[cfg_attr(
    models_missing,
    ignore = "needs the shared model data: ../shared/models or VSWARM_MODELS"
)]
fn every_output_buffer_holds_exactly_what_the_decoding_reads() {
    let Some(dir) = models_for_test(root(), MODEL, "detector") else {
        return;
    };
    for runtime in RUNTIMES {
        let detector = Detector::load(&dir.join(MODEL), &options(runtime)).unwrap();
        let outputs = detector.output_tensors();
        let mut dims: Vec<Vec<usize>> = outputs.iter().map(|o| o.dims.clone()).collect();
        dims.sort();
        assert_eq!(
            dims,
            [vec![1], vec![1, 10], vec![1, 10], vec![1, 10, 4]],
            "{runtime}"
        );
        let mut bytes: Vec<usize> = outputs.iter().map(|o| o.buffer_bytes).collect();
        bytes.sort();
        assert_eq!(bytes, [1, 10, 10, 40], "{runtime}");
        for tensor in outputs {
            assert_eq!(tensor.element, Element::Uint8, "{runtime} {}", tensor.name);
            assert_eq!(
                tensor.layout_bytes(),
                Some(tensor.buffer_bytes),
                "{runtime} {}",
                tensor.name
            );
            assert!(tensor.quantization.is_some(), "{runtime} {}", tensor.name);
        }
        assert_eq!(
            detector.input_tensor().buffer_bytes,
            320 * 320 * 3,
            "{runtime}"
        );
    }
}

#[test]
#[cfg_attr(
    models_missing,
    ignore = "needs the shared model data: ../shared/models or VSWARM_MODELS"
)]
fn litert_kernel_modes_all_detect_the_same_objects() {
    let Some(dir) = models_for_test(root(), MODEL, "detector") else {
        return;
    };
    let frame = frame(1);
    let count_above = |kernels| {
        let options = DetectorOptions {
            kernels,
            ..DetectorOptions::default()
        };
        let mut detector = Detector::load(&dir.join(MODEL), &options).unwrap();
        assert_eq!(detector.options().kernels, kernels);
        let detections = detector.detect(&frame).unwrap();
        assert_eq!(detections.len(), 10, "{kernels}: every slot is decoded");
        detections
    };
    let xnnpack = count_above(Kernels::Xnnpack);
    let builtin = count_above(Kernels::Builtin);
    for (a, b) in xnnpack.iter().zip(&builtin) {
        assert!((a.score - b.score).abs() < 0.1, "{a:?} {b:?}");
    }
}

#[test]
fn missing_and_foreign_model_files_are_named() {
    for runtime in RUNTIMES {
        let err = Detector::load(Path::new("/nonexistent/model.tflite"), &options(runtime))
            .err()
            .unwrap();
        assert_eq!(
            err.to_string(),
            "/nonexistent/model.tflite: no such model file"
        );
    }
    let dir = std::env::temp_dir().join(format!("vswarm-det-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // The second is what fuzzing found: a flatbuffer header with nothing behind it, on which
    // LiteRT's reader throws a C++ exception through its C API; uncaught, it aborts the process.
    // The fuzzer's other find, a real model with 11 bytes changed, is rebuilt and loaded in
    // `a_damaged_copy_of_the_real_model_is_refused`.
    let junks: [&[u8]; 2] = [b"not a flatbuffer", b"\x1c\x00\x00\x00TFL3\x00\x00\x00\x00"];
    let junk = dir.join("junk.tflite");
    for bytes in junks {
        std::fs::write(&junk, bytes).unwrap();
        for runtime in RUNTIMES {
            let err = Detector::load(&junk, &options(runtime))
                .err()
                .unwrap()
                .to_string();
            assert!(
                err.contains("junk.tflite") && err.contains("not a TFLite model"),
                "{runtime}: {err}"
            );
            assert_eq!(err.lines().count(), 1, "{err}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Finds of the model fuzz target on 2026-12-18, as (offset, new byte) of the shared model; the
/// damaged copies are made by the test rather than committed, as the model is never committed.
/// This one: LiteRT's reader threw "Span::at failed bounds check" through its C API, which
/// aborted the process.
const THROWS: [(usize, u8); 11] = [
    (157, 255),
    (158, 255),
    (8027, 50),
    (1861356, 56),
    (2198032, 110),
    (2198033, 97),
    (2198034, 109),
    (2198035, 101),
    (3074380, 110),
    (3074382, 109),
    (3074383, 101),
];

/// The flatbuffer verifies, but a tensor's size does not match its shape: TensorFlow Lite's
/// interpreter refuses it; LiteRT died of SIGSEGV.
const RESIZED: [(usize, u8); 10] = [
    (1557822, 159),
    (1710114, 3),
    (2289785, 196),
    (2547966, 54),
    (2825611, 41),
    (3163344, 253),
    (3163345, 255),
    (3196391, 16),
    (3310762, 64),
    (3658011, 47),
];

/// A tensor's 15 zero points against 1 scale: TensorFlow Lite's interpreter refuses it; LiteRT
/// died of SIGSEGV.
const REQUANTIZED: [(usize, u8); 30] = [
    (28431, 45),
    (28432, 0),
    (1276049, 36),
    (1557822, 159),
    (2289785, 196),
    (2547966, 54),
    (2588948, 255),
    (2588949, 255),
    (2588950, 212),
    (2588951, 45),
    (2588952, 240),
    (2588953, 80),
    (2844984, 244),
    (3074648, 255),
    (3074649, 255),
    (3074650, 255),
    (3074651, 255),
    (3082667, 8),
    (3085820, 15),
    (3310762, 64),
    (3380482, 1),
    (3582848, 1),
    (3582849, 0),
    (3582850, 0),
    (3582851, 0),
    (3582852, 0),
    (3582853, 0),
    (3582854, 0),
    (3582855, 133),
    (3658011, 47),
];

/// TensorFlow Lite loads it; LiteRT died of SIGSEGV reading it (a memcpy in
/// `LiteRtCreateModelFromFile`). A probe process reads it first now.
const UNREAD: [(usize, u8); 18] = [
    (268, 0),
    (862311, 183),
    (893923, 51),
    (1531250, 235),
    (1531251, 3),
    (1531252, 255),
    (1531253, 240),
    (1531254, 209),
    (1531255, 50),
    (1531256, 242),
    (1531257, 19),
    (1557822, 159),
    (2289785, 196),
    (2547966, 54),
    (3310762, 64),
    (3417290, 218),
    (3417291, 196),
    (3658011, 47),
];

/// The shared model with `damage` done to it, written as `dir/name`.
fn damaged_copy(models: &Path, dir: &Path, name: &str, damage: impl FnOnce(&mut [u8])) -> PathBuf {
    let mut bytes = std::fs::read(models.join(MODEL)).unwrap();
    damage(&mut bytes);
    let path = dir.join(name);
    std::fs::write(&path, &bytes).unwrap();
    path
}

/// A damage setting the (offset, new byte) `changes`.
fn changed(changes: &[(usize, u8)]) -> impl FnOnce(&mut [u8]) + '_ {
    move |bytes| {
        for &(at, byte) in changes {
            bytes[at] = byte;
        }
    }
}

/// Why loading `path` through `runtime` was refused; a failure if it loaded.
fn refusal(path: &Path, runtime: Runtime) -> String {
    Detector::load(path, &options(runtime))
        .err()
        .unwrap_or_else(|| panic!("{runtime}: {} loaded", path.display()))
        .to_string()
}

/// Every damaged copy the fuzz target found is refused, naming the file, before the runtime that
/// crashed on it reads it.
#[test]
#[cfg_attr(
    models_missing,
    ignore = "needs the shared model data: ../shared/models or VSWARM_MODELS"
)]
fn a_damaged_copy_of_the_real_model_is_refused() {
    let Some(models) = models_for_test(root(), MODEL, "damaged model") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let at = dir.path();
    let throws = damaged_copy(&models, at, "damaged.tflite", changed(&THROWS));
    // The fuzzer's third find, reduced to a damage made here: bytes 1,639,169 to 3,202,768
    // overwritten with 0xFF. The flatbuffer no longer verifies; LiteRT, which does not verify,
    // read out of bounds and died of SIGSEGV. It must be refused before LiteRT reads it.
    let overwritten = damaged_copy(&models, at, "overwritten.tflite", |b| {
        b[1_639_169..=3_202_768].fill(0xff)
    });
    let resized = damaged_copy(&models, at, "resized.tflite", changed(&RESIZED));
    let requantized = damaged_copy(&models, at, "requantized.tflite", changed(&REQUANTIZED));
    // One byte of an output tensor's name made 0xAA, which is not UTF-8. tflitec 0.5.2 unwraps
    // the name and panicked; the process exited 101 without a word.
    let renamed = damaged_copy(&models, at, "renamed.tflite", |b| b[3_085_867] = 0xaa);
    let unread = damaged_copy(&models, at, "unread.tflite", changed(&UNREAD));
    for runtime in RUNTIMES {
        let err = refusal(&renamed, runtime);
        assert!(
            err.contains("renamed.tflite") && err.contains("not UTF-8"),
            "{runtime}: {err}"
        );
        assert_eq!(err.lines().count(), 1, "{err}");
        let err = refusal(&overwritten, runtime);
        assert!(
            err.contains("overwritten.tflite") && err.contains("not a TFLite model"),
            "{runtime}: {err}"
        );
        for (path, name) in [
            (&throws, "damaged.tflite"),
            (&resized, "resized.tflite"),
            (&requantized, "requantized.tflite"),
        ] {
            let err = refusal(path, runtime);
            assert!(err.contains(name), "{runtime}: {err}");
        }
    }
    let err = refusal(&unread, Runtime::Litert);
    assert!(
        err.contains("unread.tflite") && err.contains("LiteRT crashed reading it"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
}

/// Position of field `field` of the flatbuffer table at `table`, if present.
fn field(buf: &[u8], table: usize, field: usize) -> Option<usize> {
    let i32_at = |p: usize| i32::from_le_bytes(buf[p..p + 4].try_into().unwrap());
    let u16_at = |p: usize| u16::from_le_bytes(buf[p..p + 2].try_into().unwrap()) as usize;
    let vtable = (table as i64 - i32_at(table) as i64) as usize;
    let slot = 4 + 2 * field;
    (slot < u16_at(vtable))
        .then(|| u16_at(vtable + slot))
        .filter(|&offset| offset != 0)
        .map(|offset| table + offset)
}

/// Follows the unsigned offset stored at `p`.
fn follow(buf: &[u8], p: usize) -> usize {
    p + u32::from_le_bytes(buf[p..p + 4].try_into().unwrap()) as usize
}

/// Positions of the first subgraph's input and output index vectors (length word first) in a
/// TFLite flatbuffer: Model.subgraphs is field 2, SubGraph.inputs and .outputs fields 1 and 2.
fn subgraph_io(buf: &[u8]) -> (usize, usize) {
    let model = follow(buf, 0);
    let subgraphs = follow(buf, field(buf, model, 2).unwrap());
    let subgraph = follow(buf, subgraphs + 4);
    let inputs = follow(buf, field(buf, subgraph, 1).unwrap());
    let outputs = follow(buf, field(buf, subgraph, 2).unwrap());
    (inputs, outputs)
}

/// Drops Model.signature_defs (field 7) by clearing its vtable slot, so that runtimes take the
/// model's inputs and outputs from its subgraph (LiteRT would refuse a subgraph that disagrees
/// with its signature before the detector sees the outputs).
fn without_signatures(buf: &mut [u8]) {
    let model = follow(buf, 0);
    let vtable = (model as i64
        - i32::from_le_bytes(buf[model..model + 4].try_into().unwrap()) as i64)
        as usize;
    let slot = vtable + 4 + 2 * 7;
    if slot + 2 <= vtable + u16::from_le_bytes(buf[vtable..vtable + 2].try_into().unwrap()) as usize
    {
        buf[slot..slot + 2].copy_from_slice(&[0, 0]);
    }
}

#[test]
#[cfg_attr(
    models_missing,
    ignore = "needs the shared model data: ../shared/models or VSWARM_MODELS"
)]
fn models_with_unexpected_outputs_are_refused_naming_their_shapes() {
    let Some(dir) = models_for_test(root(), MODEL, "detector") else {
        return;
    };
    let original = std::fs::read(dir.join(MODEL)).unwrap();
    let (inputs, outputs) = subgraph_io(&original);
    assert_eq!(original[outputs..outputs + 4], 4u32.to_le_bytes());
    let out = std::env::temp_dir().join(format!("vswarm-det-outputs-{}", std::process::id()));
    std::fs::create_dir_all(&out).unwrap();

    // One output fewer: the vector's length word says 3.
    let mut three = original.clone();
    without_signatures(&mut three);
    three[outputs..outputs + 4].copy_from_slice(&3u32.to_le_bytes());
    let path = out.join("three_outputs.tflite");
    std::fs::write(&path, &three).unwrap();
    for runtime in RUNTIMES {
        let err = Detector::load(&path, &options(runtime))
            .err()
            .unwrap()
            .to_string();
        assert!(
            err.contains("three_outputs.tflite")
                && err.contains("3 outputs")
                && err.contains("expected 4"),
            "{runtime}: {err}"
        );
    }

    // Four outputs, but the first is the input image.
    let mut image_out = original.clone();
    without_signatures(&mut image_out);
    let input_tensor = original[inputs + 4..inputs + 8].to_vec();
    image_out[outputs + 4..outputs + 8].copy_from_slice(&input_tensor);
    let path = out.join("image_output.tflite");
    std::fs::write(&path, &image_out).unwrap();
    for runtime in RUNTIMES {
        let err = Detector::load(&path, &options(runtime))
            .err()
            .unwrap()
            .to_string();
        assert!(
            err.contains("image_output.tflite")
                && err.contains("[1, 320, 320, 3]")
                && err.contains("boxes [1, N, 4]"),
            "{runtime}: {err}"
        );
    }
    std::fs::remove_dir_all(&out).unwrap();
}
