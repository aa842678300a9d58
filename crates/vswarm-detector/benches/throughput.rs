//! Detector throughput of the shared model, both runtimes side by side in one run: one interpreter
//! on 1 and on 2 threads, and a pool of two single-threaded interpreters (one per core) detecting
//! a camera tick's frames together. Prints a note and measures nothing without the model.

use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use image::RgbImage;
use vswarm_detector::{Detector, DetectorOptions, DetectorPool, Runtime};

const MODEL: &str = "../shared/models/thymio_ssd_fpnlite320_unwarped_uint8.tflite";
const FRAMES: usize = 4;

fn throughput(c: &mut Criterion) {
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    let path = root.join(MODEL);
    if !path.exists() {
        eprintln!("skipped: no detector model at {}", path.display());
        return;
    }
    let frames: Vec<RgbImage> = (0..FRAMES as u32)
        .map(|s| {
            RgbImage::from_fn(320, 200, |x, y| {
                image::Rgb([((x + y + s) % 251) as u8, 120, 90])
            })
        })
        .collect();
    let refs: Vec<&RgbImage> = frames.iter().collect();
    let mut group = c.benchmark_group("detector");
    group.sample_size(10);
    group.throughput(Throughput::Elements(FRAMES as u64));
    for runtime in [Runtime::Litert, Runtime::Tflitec] {
        for threads in [1, 2] {
            let options = DetectorOptions {
                runtime,
                threads,
                ..DetectorOptions::default()
            };
            let mut one = Detector::load(&path, &options).unwrap();
            group.bench_function(
                format!("{runtime}, 1 interpreter x {threads} threads"),
                |b| b.iter(|| frames.iter().map(|f| one.detect(f).unwrap()).count()),
            );
        }
        let options = DetectorOptions {
            runtime,
            ..DetectorOptions::default()
        };
        let pool = DetectorPool::load(&path, &options, 2).unwrap();
        group.bench_function(format!("{runtime}, pool of 2 x 1 thread"), |b| {
            b.iter(|| pool.detect_all(&refs).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, throughput);
criterion_main!(benches);
