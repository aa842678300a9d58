//! How the detector model is run: which runtime, on which accelerator, with which CPU kernels and
//! how many threads an interpreter may use.

use std::fmt;
use std::str::FromStr;

/// The library that runs the model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Runtime {
    /// LiteRT 2.1.4 (today's TensorFlow Lite), opened from `libLiteRt.so`.
    #[default]
    Litert,
    /// TensorFlow Lite 2.6 (2021) through tflitec 0.5.2.
    Tflitec,
}

/// The hardware LiteRT compiles the model for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Accelerator {
    #[default]
    Cpu,
    /// LiteRT's WebGPU accelerator (Vulkan underneath); no fallback to the CPU.
    Gpu,
}

/// LiteRT's CPU kernels.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Kernels {
    /// XNNPACK's int8 kernels (LiteRT's default, the fast ones).
    #[default]
    Xnnpack,
    /// LiteRT's built-in optimised kernels.
    Builtin,
    /// LiteRT's reference kernels.
    Reference,
}

/// Everything that selects how a detector runs; the model file is given apart.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DetectorOptions {
    pub runtime: Runtime,
    pub accelerator: Accelerator,
    pub kernels: Kernels,
    /// Threads of one interpreter (at least 1). Parallelism across robots comes from the pool.
    pub threads: usize,
}

impl Default for DetectorOptions {
    fn default() -> Self {
        Self {
            runtime: Runtime::default(),
            accelerator: Accelerator::default(),
            kernels: Kernels::default(),
            threads: 1,
        }
    }
}

impl DetectorOptions {
    /// A refusal of settings the chosen runtime cannot honour (tflitec has neither a GPU nor
    /// kernel modes here), naming the setting.
    pub fn check(&self) -> Result<(), String> {
        if self.threads == 0 {
            return Err("detector threads 0: expected at least 1".into());
        }
        if self.runtime == Runtime::Tflitec {
            if self.accelerator != Accelerator::Cpu {
                return Err(format!(
                    "detector accelerator '{}' needs runtime 'litert'; 'tflitec' runs on the cpu only",
                    self.accelerator
                ));
            }
            if self.kernels != Kernels::Xnnpack {
                return Err(format!(
                    "detector kernels '{}' need runtime 'litert'; 'tflitec' has its own",
                    self.kernels
                ));
            }
        }
        Ok(())
    }
}

impl fmt::Display for DetectorOptions {
    /// e.g. `litert (cpu, xnnpack kernels, 1 thread)`, `tflitec (1 thread)`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let threads = match self.threads {
            1 => "1 thread".to_string(),
            n => format!("{n} threads"),
        };
        match self.runtime {
            Runtime::Litert => match self.accelerator {
                Accelerator::Cpu => write!(f, "litert (cpu, {} kernels, {threads})", self.kernels),
                Accelerator::Gpu => write!(f, "litert (gpu)"),
            },
            Runtime::Tflitec => write!(f, "tflitec ({threads})"),
        }
    }
}

/// Names and values of an option enum, for parsing and printing.
trait Named: Sized + Copy + PartialEq + 'static {
    const WHAT: &'static str;
    const ALL: &'static [(Self, &'static str)];

    fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(v, _)| *v == self)
            .map_or("?", |(_, n)| n)
    }

    fn parse(text: &str) -> Result<Self, String> {
        Self::ALL
            .iter()
            .find(|(_, n)| *n == text)
            .map(|(v, _)| *v)
            .ok_or_else(|| {
                let names: Vec<&str> = Self::ALL.iter().map(|(_, n)| *n).collect();
                format!(
                    "unknown {} '{text}': expected {}",
                    Self::WHAT,
                    names.join(" or ")
                )
            })
    }
}

impl Named for Runtime {
    const WHAT: &'static str = "detector runtime";
    const ALL: &'static [(Self, &'static str)] =
        &[(Runtime::Litert, "litert"), (Runtime::Tflitec, "tflitec")];
}

impl Named for Accelerator {
    const WHAT: &'static str = "detector accelerator";
    const ALL: &'static [(Self, &'static str)] =
        &[(Accelerator::Cpu, "cpu"), (Accelerator::Gpu, "gpu")];
}

impl Named for Kernels {
    const WHAT: &'static str = "detector kernels";
    const ALL: &'static [(Self, &'static str)] = &[
        (Kernels::Xnnpack, "xnnpack"),
        (Kernels::Builtin, "builtin"),
        (Kernels::Reference, "reference"),
    ];
}

macro_rules! text_forms {
    ($($t:ty),*) => {$(
        impl FromStr for $t {
            type Err = String;
            fn from_str(text: &str) -> Result<Self, String> {
                <$t as Named>::parse(text)
            }
        }
        impl fmt::Display for $t {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.name())
            }
        }
    )*};
}

text_forms!(Runtime, Accelerator, Kernels);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_names_list_the_allowed_ones() {
        for runtime in [Runtime::Litert, Runtime::Tflitec] {
            assert_eq!(runtime.to_string().parse::<Runtime>(), Ok(runtime));
        }
        assert_eq!("builtin".parse::<Kernels>(), Ok(Kernels::Builtin));
        assert_eq!(
            "tensorflow".parse::<Runtime>(),
            Err("unknown detector runtime 'tensorflow': expected litert or tflitec".into())
        );
        assert_eq!(
            "tpu".parse::<Accelerator>(),
            Err("unknown detector accelerator 'tpu': expected cpu or gpu".into())
        );
    }

    #[test]
    fn tflitec_refuses_litert_only_settings() {
        let tflitec = DetectorOptions {
            runtime: Runtime::Tflitec,
            ..DetectorOptions::default()
        };
        assert_eq!(tflitec.check(), Ok(()));
        let gpu = DetectorOptions {
            accelerator: Accelerator::Gpu,
            ..tflitec
        };
        assert!(gpu.check().unwrap_err().contains("needs runtime 'litert'"));
        let zero = DetectorOptions {
            threads: 0,
            ..DetectorOptions::default()
        };
        assert!(zero.check().unwrap_err().contains("at least 1"));
    }
}
