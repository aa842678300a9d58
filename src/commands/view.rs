//! `vswarm-twin view`: one robot's view of a random scene as PNGs, raw and unwarped, with the true
//! boxes (green) and the detector's boxes (red: robots, orange: feet) drawn on the unwarped frame;
//! with `--i420`, the raw frame also as the Pi camera's raw I420 bytes (a camera stand-in for the
//! onboard binary, `--camera-command "cat raw.i420"`).

use std::path::PathBuf;

use clap::Args;
use image::{Rgb, RgbImage};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use vswarm_controller::PixelBox;
use vswarm_eval::random_scene;
use vswarm_render::{Instance, Look, render_view};
use vswarm_spec::{load_arena, load_robot_model};

use super::project_files::resolve;
use super::render_rig::{
    MeasureFiles, RenderArgs, load_detector, onboard_detection, robot_cameras, seeded_scene,
};
use crate::error::CliError;
use crate::values::{parse_count, parse_whole};

/// The options of `view`.
#[derive(Debug, Args)]
pub struct ViewArgs {
    /// Seed of the scene.
    #[arg(long, default_value = "0", value_parser = parse_whole, allow_hyphen_values = true)]
    pub seed: u64,

    /// Other robots placed mostly in view.
    #[arg(long, default_value = "5", value_parser = parse_count, allow_hyphen_values = true)]
    pub robots: u64,

    /// Which real robot's camera looks (0-based, modulo the calibrations).
    #[arg(long, default_value = "0", value_parser = parse_whole, allow_hyphen_values = true)]
    pub camera_robot: u64,

    /// Directory receiving raw.png and unwarped.png.
    #[arg(long, value_name = "DIR", default_value = ".")]
    pub out_dir: PathBuf,

    /// Also write the raw frame as raw.i420: the bytes `rpicam-vid --codec yuv420` writes.
    #[arg(long)]
    pub i420: bool,

    /// Draw only the true boxes (no detector model needed).
    #[arg(long)]
    pub no_detector: bool,

    #[command(flatten)]
    pub files: MeasureFiles,

    #[command(flatten)]
    pub render: RenderArgs,
}

pub fn run(args: &ViewArgs) -> Result<(), CliError> {
    let arena = load_arena(&resolve(&args.files.arena))?;
    let model = load_robot_model(&resolve(&args.files.robot_model))?;
    if !args.out_dir.is_dir() {
        return Err(CliError::bad_input(format!(
            "--out-dir {}: not a directory",
            args.out_dir.display()
        )));
    }
    let cameras = robot_cameras(&args.render, &model)?;
    let camera = &cameras[args.camera_robot as usize % cameras.len()];
    let mut detector = if args.no_detector {
        None
    } else {
        Some(load_detector(&args.render, &model)?)
    };
    let mut rng = ChaCha8Rng::seed_from_u64(args.seed);
    let layout = random_scene(&arena, args.robots as usize, &mut rng);
    let scene = seeded_scene(&arena, &model, args.seed);
    let view = render_view(
        &scene,
        &layout.robots,
        0,
        camera,
        &Look::default(),
        args.seed,
    );
    let detections: Vec<PixelBox> = match detector.as_mut() {
        Some(d) => {
            let raw = d
                .detect(&view.unwarped)
                .map_err(|e| CliError::failed(e.to_string()))?;
            onboard_detection(&model).postprocess(&raw)
        }
        None => Vec::new(),
    };
    let mut annotated = view.unwarped.clone();
    for b in view
        .boxes
        .iter()
        .filter(|b| matches!(b.instance, Instance::Robot(_)))
    {
        draw_box(
            &mut annotated,
            [b.xmin, b.ymin, b.xmax, b.ymax],
            Rgb([40, 230, 60]),
        );
    }
    for d in &detections {
        let colour = if d.class == 0 {
            Rgb([255, 30, 30])
        } else {
            Rgb([255, 160, 0])
        };
        draw_box(&mut annotated, [d.xmin, d.ymin, d.xmax, d.ymax], colour);
    }
    let raw_path = args.out_dir.join("raw.png");
    let unwarped_path = args.out_dir.join("unwarped.png");
    for (image, path) in [(&view.raw, &raw_path), (&annotated, &unwarped_path)] {
        let mut png = std::io::Cursor::new(Vec::new());
        image
            .write_to(&mut png, image::ImageFormat::Png)
            .map_err(|e| CliError::failed(format!("{}: {e}", path.display())))?;
        vswarm_output::write_atomically(path, png.get_ref()).map_err(CliError::failed)?;
    }
    println!("{} and {}", raw_path.display(), unwarped_path.display());
    if args.i420 {
        let path = args.out_dir.join("raw.i420");
        vswarm_output::write_atomically(&path, &vswarm_robot::rgb_to_i420(&view.raw))
            .map_err(CliError::failed)?;
        println!("{}", path.display());
    }
    for b in &view.boxes {
        if let Instance::Robot(r) = b.instance {
            let p = layout.robots[r];
            let c = layout.robots[0];
            println!(
                "truth robot {r} at {:.2} m: x {:.0}-{:.0}, y {:.0}-{:.0}{}",
                (p[0] - c[0]).hypot(p[1] - c[1]),
                b.xmin,
                b.xmax,
                b.ymin,
                b.ymax,
                if b.truncated { " (truncated)" } else { "" }
            );
        }
    }
    for d in &detections {
        println!(
            "detected class {} score {:.2}: x {:.0}-{:.0}, y {:.0}-{:.0}",
            d.class, d.score, d.xmin, d.xmax, d.ymin, d.ymax
        );
    }
    Ok(())
}

fn draw_box(image: &mut RgbImage, b: [f64; 4], colour: Rgb<u8>) {
    let (w, h) = (image.width() as i64, image.height() as i64);
    let clamp = |v: f64, hi: i64| (v.round() as i64).clamp(0, hi - 1);
    let (x0, x1) = (clamp(b[0], w), clamp(b[2] - 1.0, w));
    let (y0, y1) = (clamp(b[1], h), clamp(b[3] - 1.0, h));
    for x in x0..=x1 {
        image.put_pixel(x as u32, y0 as u32, colour);
        image.put_pixel(x as u32, y1 as u32, colour);
    }
    for y in y0..=y1 {
        image.put_pixel(x0 as u32, y as u32, colour);
        image.put_pixel(x1 as u32, y as u32, colour);
    }
}
