//! The detector's command-line flags, one set for every program that runs the detector (the
//! twin's commands and the robots' binary).

use crate::options::{Accelerator, DetectorOptions, Kernels, Runtime};

/// `--detector-runtime`, `--detector-accelerator`, `--detector-kernels`, `--detector-threads`.
#[derive(Clone, Debug, clap::Args)]
pub struct DetectorArgs {
    /// The runtime that runs the detector model: litert (LiteRT 2.1.4, fetched by
    /// scripts/fetch-litert) or tflitec (TensorFlow Lite 2.6).
    #[arg(
        id = "detector_runtime",
        long = "detector-runtime",
        value_name = "NAME",
        default_value = "litert"
    )]
    pub runtime: Runtime,

    /// Where LiteRT runs the model: cpu, or gpu (LiteRT's WebGPU accelerator; fails without a
    /// Vulkan adapter, no fallback).
    #[arg(
        id = "detector_accelerator",
        long = "detector-accelerator",
        value_name = "NAME",
        default_value = "cpu"
    )]
    pub accelerator: Accelerator,

    /// LiteRT's CPU kernels: xnnpack, builtin or reference.
    #[arg(
        id = "detector_kernels",
        long = "detector-kernels",
        value_name = "NAME",
        default_value = "xnnpack"
    )]
    pub kernels: Kernels,

    /// Threads of each detector interpreter.
    #[arg(id = "detector_threads", long = "detector-threads", value_name = "N", default_value = "1",
          value_parser = parse_threads, allow_hyphen_values = true)]
    pub threads: u16,
}

impl DetectorArgs {
    /// The options these flags select, checked against the runtime.
    pub fn options(&self) -> Result<DetectorOptions, String> {
        let options = DetectorOptions {
            runtime: self.runtime,
            accelerator: self.accelerator,
            kernels: self.kernels,
            threads: self.threads as usize,
        };
        options.check()?;
        Ok(options)
    }

    /// The flags that select `options`, to hand the same settings to another program.
    pub fn to_flags(options: &DetectorOptions) -> Vec<String> {
        vec![
            format!("--detector-runtime={}", options.runtime),
            format!("--detector-accelerator={}", options.accelerator),
            format!("--detector-kernels={}", options.kernels),
            format!("--detector-threads={}", options.threads),
        ]
    }
}

fn parse_threads(text: &str) -> Result<u16, String> {
    vswarm_spec::parse_whole_number_between(text, 1, 64).map(|n| n as u16)
}
