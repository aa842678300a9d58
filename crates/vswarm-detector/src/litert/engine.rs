//! One compiled LiteRT model with its input and output buffers.
//!
//! The output buffers are sized from the compiled model (its buffer requirements and its output
//! layouts after allocation), never from the signature: the detector's post-processing outputs
//! are declared with shape `[]`, and buffers sized from that let LiteRT write past them.

use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_int, c_ulong, c_void};
use std::path::Path;
use std::ptr;

use litert_sys as sys;

use super::api::Api;
use super::library::litert;
use crate::engine::{Element, Engine, TensorInfo};
use crate::options::{Accelerator, DetectorOptions, Kernels};
use crate::quiet::quietly;

/// The opaque-options identifier LiteRT's CPU accelerator reads its settings under.
const CPU_OPTIONS_ID: &CStr = c"xnnpack";

pub(crate) struct LitertEngine {
    api: &'static Api,
    env: sys::LiteRtEnvironment,
    model: sys::LiteRtModel,
    options: sys::LiteRtOptions,
    compiled: sys::LiteRtCompiledModel,
    input_buffer: sys::LiteRtTensorBuffer,
    output_buffers: Vec<sys::LiteRtTensorBuffer>,
    input: TensorInfo,
    outputs: Vec<TensorInfo>,
    // Read by LiteRT through the environment, which may keep the pointer.
    library_dir: CString,
}

// SAFETY: the handles belong to this engine alone and are used only through `&mut self` (or in
// `drop`), so never from two threads at once; LiteRT's CPU objects have no thread affinity.
unsafe impl Send for LitertEngine {}

unsafe extern "C" {
    /// `src/litert/barrier.cpp`: calls `create`, storing its status; 1 with the message in `what`
    /// if it threw a C++ exception.
    fn vswarm_litert_create_model_from_file(
        create: unsafe extern "C" fn(*const c_char, *mut sys::LiteRtModel) -> sys::LiteRtStatus,
        path: *const c_char,
        model: *mut sys::LiteRtModel,
        status: *mut sys::LiteRtStatus,
        what: *mut c_char,
        what_len: c_ulong,
    ) -> c_int;
}

impl LitertEngine {
    /// The model at `path` compiled as `options` say; LiteRT's own error lines, if any, are part
    /// of the error.
    pub(crate) fn load(path: &Path, options: &DetectorOptions) -> Result<Self, String> {
        // The library first, so that a missing one is said before anything about the model.
        litert()?;
        crate::tflite::verify_model_file(path)?;
        let (result, litert_errors) = quietly(|| Self::load_logging(path, options));
        result.map_err(|e| match litert_errors.is_empty() {
            true => e,
            false => format!("{e}; LiteRT says: {}", litert_errors.join("; ")),
        })
    }

    fn load_logging(path: &Path, options: &DetectorOptions) -> Result<Self, String> {
        let opened = litert()?;
        let api = &opened.api;
        let library_dir = CString::new(opened.dir.to_string_lossy().as_bytes())
            .map_err(|_| "the library's folder has a NUL in its name".to_string())?;
        let path_c = CString::new(path.to_str().ok_or("path is not UTF-8")?)
            .map_err(|_| "path has a NUL in it".to_string())?;
        super::probe::reading_survives(
            vswarm_litert_create_model_from_file,
            api.LiteRtCreateModelFromFile,
            &path_c,
        )?;
        let mut engine = Self {
            api,
            env: ptr::null_mut(),
            model: ptr::null_mut(),
            options: ptr::null_mut(),
            compiled: ptr::null_mut(),
            input_buffer: ptr::null_mut(),
            output_buffers: Vec::new(),
            input: placeholder(),
            outputs: Vec::new(),
            library_dir,
        };
        // From here on, whatever was created is released by `drop` if a later step fails.
        engine.create_environment(options.accelerator)?;
        let mut what = [0 as c_char; 512];
        let mut status: sys::LiteRtStatus = 0;
        // SAFETY: LiteRT's own function, called through the barrier with a valid C string, an
        // out-pointer to a null handle and to the status, and a buffer for a message.
        let threw = unsafe {
            vswarm_litert_create_model_from_file(
                api.LiteRtCreateModelFromFile,
                path_c.as_ptr(),
                &mut engine.model,
                &mut status,
                what.as_mut_ptr(),
                what.len() as c_ulong,
            )
        };
        if threw != 0 {
            // SAFETY: the barrier wrote a NUL-terminated message into `what`.
            let what = unsafe { CStr::from_ptr(what.as_ptr()) };
            return Err(format!(
                "not a TFLite model LiteRT can read (it threw: {})",
                what.to_string_lossy()
            ));
        }
        api.check(status, "not a TFLite model LiteRT can read")?;
        engine.compile(options)?;
        engine.bind_buffers()?;
        Ok(engine)
    }

    fn create_environment(&mut self, accelerator: Accelerator) -> Result<(), String> {
        let api = self.api;
        // Only the accelerator asked for is loaded (LiteRT would otherwise try them all); the GPU
        // accelerator's library is looked for in the folder `libLiteRt.so` came from.
        let accelerators = match accelerator {
            Accelerator::Cpu => sys::kLiteRtHwAcceleratorCpu,
            Accelerator::Gpu => sys::kLiteRtHwAcceleratorCpu | sys::kLiteRtHwAcceleratorGpu,
        };
        let options = [
            env_option_int(
                sys::kLiteRtEnvOptionTagAutoRegisterAccelerators,
                accelerators as i64,
            ),
            env_option_str(
                sys::kLiteRtEnvOptionTagRuntimeLibraryDir,
                self.library_dir.as_ptr(),
            ),
        ];
        // SAFETY: `options` outlives the call (LiteRT copies it); the strings it points to live
        // as long as the engine.
        let status = unsafe {
            (api.LiteRtCreateEnvironment)(options.len() as i32, options.as_ptr(), &mut self.env)
        };
        api.check(status, "cannot create a LiteRT environment")
    }

    fn compile(&mut self, settings: &DetectorOptions) -> Result<(), String> {
        let api = self.api;
        // SAFETY (this block): every call gets handles created above and out-pointers to fields
        // of `self`, released in `drop`.
        unsafe {
            api.check(
                (api.LiteRtCreateOptions)(&mut self.options),
                "cannot create compilation options",
            )?;
            let accelerators = match settings.accelerator {
                Accelerator::Cpu => sys::kLiteRtHwAcceleratorCpu,
                Accelerator::Gpu => sys::kLiteRtHwAcceleratorGpu,
            };
            api.check(
                (api.LiteRtSetOptionsHardwareAccelerators)(self.options, accelerators),
                "cannot select the accelerator",
            )?;
            if settings.accelerator == Accelerator::Cpu {
                self.add_cpu_options(settings)?;
            }
            let status = (api.LiteRtCreateCompiledModel)(
                self.env,
                self.model,
                self.options,
                &mut self.compiled,
            );
            let what = match settings.accelerator {
                Accelerator::Cpu => "cannot compile the model for the cpu",
                Accelerator::Gpu => {
                    "cannot compile the model for the gpu (it needs a Vulkan adapter: libvulkan \
                     and a driver; --detector-accelerator cpu runs without)"
                }
            };
            api.check(status, what)
        }
    }

    /// The CPU settings, as the text payload LiteRT's CPU accelerator parses: the C helpers that
    /// would build it are not exported by `libLiteRt.so`.
    fn add_cpu_options(&mut self, settings: &DetectorOptions) -> Result<(), String> {
        let kernels = match settings.kernels {
            Kernels::Xnnpack => "xnnpack",
            Kernels::Builtin => "builtin",
            Kernels::Reference => "reference",
        };
        let text = format!(
            "num_threads = {}\nkernel_mode = {kernels}\n",
            settings.threads
        );
        let payload = CString::new(text)
            .expect("no NUL in the options text")
            .into_raw();
        unsafe extern "C" fn free_payload(payload: *mut c_void) {
            // SAFETY: the payload is the CString leaked below; LiteRT calls this once.
            drop(unsafe { CString::from_raw(payload.cast::<c_char>()) });
        }
        let api = self.api;
        let mut opaque: sys::LiteRtOpaqueOptions = ptr::null_mut();
        // SAFETY: the identifier is static; the payload is handed over with its destructor.
        let status = unsafe {
            (api.LiteRtCreateOpaqueOptions)(
                CPU_OPTIONS_ID.as_ptr(),
                payload.cast(),
                Some(free_payload),
                &mut opaque,
            )
        };
        if status != sys::kLiteRtStatusOk {
            // SAFETY: not handed over, so still ours.
            unsafe { free_payload(payload.cast()) };
            return api.check(status, "cannot create the CPU options");
        }
        // SAFETY: on success the options own `opaque`; on failure it is still ours to free.
        let status = unsafe { (api.LiteRtAddOpaqueOptions)(self.options, opaque) };
        if status != sys::kLiteRtStatusOk {
            unsafe { (api.LiteRtDestroyOpaqueOptions)(opaque) };
        }
        api.check(status, "cannot attach the CPU options")
    }

    /// Describes the signature's tensors with the compiled layouts and creates their buffers from
    /// the compiled model's requirements.
    fn bind_buffers(&mut self) -> Result<(), String> {
        let api = self.api;
        // SAFETY (this block): handles from above; out-pointers to locals or fields; the layouts
        // array has exactly `outputs` entries as the call is told.
        unsafe {
            let mut signature: sys::LiteRtSignature = ptr::null_mut();
            api.check(
                (api.LiteRtGetModelSignature)(self.model, 0, &mut signature),
                "the model has no signature",
            )?;
            let (mut inputs, mut outputs) = (0, 0);
            api.check(
                (api.LiteRtGetNumSignatureInputs)(signature, &mut inputs),
                "cannot count inputs",
            )?;
            api.check(
                (api.LiteRtGetNumSignatureOutputs)(signature, &mut outputs),
                "cannot count outputs",
            )?;
            if inputs != 1 {
                return Err(format!("{inputs} inputs; expected one image"));
            }
            let mut tensor: sys::LiteRtTensor = ptr::null_mut();
            api.check(
                (api.LiteRtGetSignatureInputTensorByIndex)(signature, 0, &mut tensor),
                "no input tensor",
            )?;
            let (input_type, input) = self.describe(tensor, "input")?;
            let mut requirements: sys::LiteRtTensorBufferRequirements = ptr::null_mut();
            api.check(
                (api.LiteRtGetCompiledModelInputBufferRequirements)(
                    self.compiled,
                    0,
                    0,
                    &mut requirements,
                ),
                "no input buffer requirements",
            )?;
            self.input_buffer = self.create_buffer(&input_type, requirements, "input")?;
            self.input = TensorInfo {
                buffer_bytes: self.buffer_size(self.input_buffer)?,
                ..input
            };

            let mut layouts = vec![sys::LiteRtLayout::default(); outputs];
            api.check(
                (api.LiteRtGetCompiledModelOutputTensorLayouts)(
                    self.compiled,
                    0,
                    outputs,
                    layouts.as_mut_ptr(),
                    true,
                ),
                "no compiled output layouts",
            )?;
            for (i, layout) in layouts.into_iter().enumerate() {
                let mut tensor: sys::LiteRtTensor = ptr::null_mut();
                api.check(
                    (api.LiteRtGetSignatureOutputTensorByIndex)(signature, i, &mut tensor),
                    &format!("no output {i}"),
                )?;
                let (mut tensor_type, info) = self.describe(tensor, &format!("output {i}"))?;
                tensor_type.layout = layout;
                let mut requirements: sys::LiteRtTensorBufferRequirements = ptr::null_mut();
                api.check(
                    (api.LiteRtGetCompiledModelOutputBufferRequirements)(
                        self.compiled,
                        0,
                        i,
                        &mut requirements,
                    ),
                    &format!("no buffer requirements for output {i}"),
                )?;
                let buffer = self.create_buffer(&tensor_type, requirements, &info.name)?;
                self.output_buffers.push(buffer);
                self.outputs.push(TensorInfo {
                    dims: layout_dims(&layout),
                    buffer_bytes: self.buffer_size(buffer)?,
                    ..info
                });
            }
        }
        Ok(())
    }

    /// The tensor's ranked type and what the detector needs to know of it.
    fn describe(
        &self,
        tensor: sys::LiteRtTensor,
        fallback_name: &str,
    ) -> Result<(sys::LiteRtRankedTensorType, TensorInfo), String> {
        let api = self.api;
        // SAFETY (this block): `tensor` belongs to the model, alive; out-pointers to locals.
        unsafe {
            let mut type_id = 0;
            api.check(
                (api.LiteRtGetTensorTypeId)(tensor, &mut type_id),
                &format!("{fallback_name}: no type"),
            )?;
            if type_id != sys::kLiteRtRankedTensorType {
                return Err(format!("{fallback_name} has no fixed rank"));
            }
            let mut ranked = sys::LiteRtRankedTensorType::default();
            api.check(
                (api.LiteRtGetRankedTensorType)(tensor, &mut ranked),
                &format!("{fallback_name}: no ranked type"),
            )?;
            let mut name_ptr: *const c_char = ptr::null();
            let name = if (api.LiteRtGetTensorName)(tensor, &mut name_ptr) == sys::kLiteRtStatusOk
                && !name_ptr.is_null()
            {
                CStr::from_ptr(name_ptr).to_string_lossy().into_owned()
            } else {
                String::new()
            };
            let mut quantization_type = sys::kLiteRtQuantizationNone;
            let mut quantization = None;
            if (api.LiteRtGetQuantizationTypeId)(tensor, &mut quantization_type)
                == sys::kLiteRtStatusOk
                && quantization_type == sys::kLiteRtQuantizationPerTensor
            {
                let mut q = sys::LiteRtQuantizationPerTensor::default();
                api.check(
                    (api.LiteRtGetPerTensorQuantization)(tensor, &mut q),
                    &format!("{fallback_name}: no quantization"),
                )?;
                quantization = Some((q.scale, q.zero_point)).filter(|(s, _)| *s != 0.0);
            }
            let element = match ranked.element_type {
                sys::kLiteRtElementTypeUInt8 => Element::Uint8,
                sys::kLiteRtElementTypeFloat32 => Element::Float32,
                _ => Element::Other,
            };
            let info = TensorInfo {
                name: if name.is_empty() {
                    fallback_name.into()
                } else {
                    name
                },
                element,
                dims: layout_dims(&ranked.layout),
                buffer_bytes: 0,
                quantization,
            };
            Ok((ranked, info))
        }
    }

    fn create_buffer(
        &self,
        tensor_type: &sys::LiteRtRankedTensorType,
        requirements: sys::LiteRtTensorBufferRequirements,
        name: &str,
    ) -> Result<sys::LiteRtTensorBuffer, String> {
        let api = self.api;
        let mut buffer: sys::LiteRtTensorBuffer = ptr::null_mut();
        // SAFETY: the requirements belong to the compiled model, alive; `tensor_type` is a
        // valid ranked type; the buffer is released in `drop` (its caller stores it at once).
        let status = unsafe {
            (api.LiteRtCreateManagedTensorBufferFromRequirements)(
                self.env,
                tensor_type,
                requirements,
                &mut buffer,
            )
        };
        api.check(status, &format!("cannot create the buffer of {name}"))?;
        Ok(buffer)
    }

    fn buffer_size(&self, buffer: sys::LiteRtTensorBuffer) -> Result<usize, String> {
        let mut size = 0;
        // SAFETY: a live buffer and an out-pointer to a local.
        let status = unsafe { (self.api.LiteRtGetTensorBufferSize)(buffer, &mut size) };
        self.api.check(status, "no buffer size")?;
        Ok(size)
    }

    /// The buffer's host memory for the closure, locked around it.
    fn with_locked<T>(
        &self,
        buffer: sys::LiteRtTensorBuffer,
        mode: sys::LiteRtTensorBufferLockMode,
        bytes: usize,
        use_memory: impl FnOnce(*mut u8) -> T,
    ) -> Result<T, String> {
        let api = self.api;
        if bytes > self.buffer_size(buffer)? {
            return Err(format!(
                "a buffer is smaller than the {bytes} bytes of its tensor"
            ));
        }
        let mut host: *mut c_void = ptr::null_mut();
        // SAFETY: a live buffer; unlocked below whatever the closure does.
        api.check(
            unsafe { (api.LiteRtLockTensorBuffer)(buffer, &mut host, mode) },
            "cannot lock a buffer",
        )?;
        if host.is_null() {
            // SAFETY: locked just above.
            unsafe { (api.LiteRtUnlockTensorBuffer)(buffer) };
            return Err("a locked buffer has no host memory".into());
        }
        let result = use_memory(host.cast());
        // SAFETY: locked just above.
        api.check(
            unsafe { (api.LiteRtUnlockTensorBuffer)(buffer) },
            "cannot unlock a buffer",
        )?;
        Ok(result)
    }
}

impl Engine for LitertEngine {
    fn input(&self) -> &TensorInfo {
        &self.input
    }

    fn outputs(&self) -> &[TensorInfo] {
        &self.outputs
    }

    fn run(&mut self, input: &[u8]) -> Result<Vec<Vec<f32>>, String> {
        let api = self.api;
        if Some(input.len()) != self.input.layout_bytes() {
            return Err(format!(
                "input of {} bytes; the model takes {:?}",
                input.len(),
                self.input.layout_bytes()
            ));
        }
        self.with_locked(
            self.input_buffer,
            sys::kLiteRtTensorBufferLockModeWrite,
            input.len(),
            // SAFETY: the locked memory holds at least `input.len()` bytes (checked by
            // `with_locked`) and does not overlap the caller's slice.
            |memory| unsafe { ptr::copy_nonoverlapping(input.as_ptr(), memory, input.len()) },
        )?;
        let mut inputs = [self.input_buffer];
        // SAFETY: buffers created from this compiled model's requirements, one per tensor.
        let status = unsafe {
            (api.LiteRtRunCompiledModel)(
                self.compiled,
                0,
                1,
                inputs.as_mut_ptr(),
                self.output_buffers.len(),
                self.output_buffers.as_mut_ptr(),
            )
        };
        api.check(status, "inference failed")?;
        self.outputs
            .iter()
            .zip(&self.output_buffers)
            .map(|(info, &buffer)| {
                let bytes = info.buffer_bytes;
                self.with_locked(
                    buffer,
                    sys::kLiteRtTensorBufferLockModeRead,
                    bytes,
                    |memory| {
                        // SAFETY: the locked memory holds at least `bytes` bytes (checked by
                        // `with_locked`), and nothing writes it while locked for reading.
                        let raw = unsafe { std::slice::from_raw_parts(memory, bytes) };
                        info.values_from(raw)
                    },
                )?
            })
            .collect()
    }
}

impl Drop for LitertEngine {
    fn drop(&mut self) {
        quietly(|| self.release());
    }
}

impl LitertEngine {
    fn release(&mut self) {
        let api = self.api;
        // SAFETY: each handle was created by this engine and is released once, dependants first;
        // null handles (a failed load) are skipped.
        unsafe {
            for &buffer in self.output_buffers.iter().chain([&self.input_buffer]) {
                if !buffer.is_null() {
                    (api.LiteRtDestroyTensorBuffer)(buffer);
                }
            }
            if !self.compiled.is_null() {
                (api.LiteRtDestroyCompiledModel)(self.compiled);
            }
            if !self.options.is_null() {
                (api.LiteRtDestroyOptions)(self.options);
            }
            if !self.model.is_null() {
                (api.LiteRtDestroyModel)(self.model);
            }
            if !self.env.is_null() {
                (api.LiteRtDestroyEnvironment)(self.env);
            }
        }
    }
}

fn layout_dims(layout: &sys::LiteRtLayout) -> Vec<usize> {
    let rank = (layout.rank() as usize).min(layout.dimensions.len());
    layout.dimensions[..rank]
        .iter()
        .map(|&d| d.max(0) as usize)
        .collect()
}

fn placeholder() -> TensorInfo {
    TensorInfo {
        name: String::new(),
        element: Element::Other,
        dims: Vec::new(),
        buffer_bytes: 0,
        quantization: None,
    }
}

fn env_option_str(tag: sys::LiteRtEnvOptionTag, text: *const c_char) -> sys::LiteRtEnvOption {
    sys::LiteRtEnvOption {
        tag,
        value: sys::LiteRtAny {
            type_: sys::kLiteRtAnyTypeString,
            __bindgen_anon_1: sys::LiteRtAny__bindgen_ty_1 { str_value: text },
        },
    }
}

fn env_option_int(tag: sys::LiteRtEnvOptionTag, value: i64) -> sys::LiteRtEnvOption {
    sys::LiteRtEnvOption {
        tag,
        value: sys::LiteRtAny {
            type_: sys::kLiteRtAnyTypeInt,
            __bindgen_anon_1: sys::LiteRtAny__bindgen_ty_1 { int_value: value },
        },
    }
}
