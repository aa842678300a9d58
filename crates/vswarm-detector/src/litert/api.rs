//! The LiteRT C functions the detector calls, looked up in `libLiteRt.so` when it is opened, so
//! that the binaries start (and every command without the detector runs) when the library is
//! absent. The signatures are litert-sys's: each is checked against its declaration at compile
//! time, without linking the symbol.

use std::os::raw::{c_char, c_int, c_void};

use libloading::Library;
use litert_sys as sys;

macro_rules! litert_api {
    ($($name:ident: fn($($arg:ty),* $(,)?) $(-> $ret:ty)?;)*) => {
        /// Function pointers into one opened `libLiteRt.so`, which stays open with them.
        #[allow(non_snake_case)]
        pub(crate) struct Api {
            $(pub(crate) $name: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)*
            _library: Library,
        }

        // A mismatch between a pointer type above and litert-sys's declaration fails to compile.
        $(const _: unsafe extern "C" fn($($arg),*) $(-> $ret)? = sys::$name;)*

        impl Api {
            /// Looks up every function in `library`, naming the first one missing.
            pub(crate) fn resolve(library: Library) -> Result<Self, String> {
                // SAFETY: each symbol is read with the type litert-sys declares for it (checked
                // above), and the pointers live in `Api` together with the library that holds
                // the code, so none outlives it.
                unsafe {
                    Ok(Self {
                        $($name: *library
                            .get::<unsafe extern "C" fn($($arg),*) $(-> $ret)?>(
                                concat!(stringify!($name), "\0").as_bytes(),
                            )
                            .map_err(|_| format!("has no function {}", stringify!($name)))?,)*
                        _library: library,
                    })
                }
            }
        }
    };
}

litert_api! {
    LiteRtCreateEnvironment: fn(c_int, *const sys::LiteRtEnvOption, *mut sys::LiteRtEnvironment)
        -> sys::LiteRtStatus;
    LiteRtDestroyEnvironment: fn(sys::LiteRtEnvironment);
    LiteRtCreateModelFromFile: fn(*const c_char, *mut sys::LiteRtModel) -> sys::LiteRtStatus;
    LiteRtDestroyModel: fn(sys::LiteRtModel);
    LiteRtGetModelSignature: fn(sys::LiteRtModel, sys::LiteRtParamIndex, *mut sys::LiteRtSignature)
        -> sys::LiteRtStatus;
    LiteRtGetNumSignatureInputs: fn(sys::LiteRtSignature, *mut sys::LiteRtParamIndex)
        -> sys::LiteRtStatus;
    LiteRtGetNumSignatureOutputs: fn(sys::LiteRtSignature, *mut sys::LiteRtParamIndex)
        -> sys::LiteRtStatus;
    LiteRtGetSignatureInputTensorByIndex: fn(
        sys::LiteRtSignature,
        sys::LiteRtParamIndex,
        *mut sys::LiteRtTensor,
    ) -> sys::LiteRtStatus;
    LiteRtGetSignatureOutputTensorByIndex: fn(
        sys::LiteRtSignature,
        sys::LiteRtParamIndex,
        *mut sys::LiteRtTensor,
    ) -> sys::LiteRtStatus;
    LiteRtGetTensorName: fn(sys::LiteRtTensor, *mut *const c_char) -> sys::LiteRtStatus;
    LiteRtGetTensorTypeId: fn(sys::LiteRtTensor, *mut sys::LiteRtTensorTypeId) -> sys::LiteRtStatus;
    LiteRtGetRankedTensorType: fn(sys::LiteRtTensor, *mut sys::LiteRtRankedTensorType)
        -> sys::LiteRtStatus;
    LiteRtGetQuantizationTypeId: fn(sys::LiteRtTensor, *mut sys::LiteRtQuantizationTypeId)
        -> sys::LiteRtStatus;
    LiteRtGetPerTensorQuantization: fn(sys::LiteRtTensor, *mut sys::LiteRtQuantizationPerTensor)
        -> sys::LiteRtStatus;
    LiteRtCreateOptions: fn(*mut sys::LiteRtOptions) -> sys::LiteRtStatus;
    LiteRtDestroyOptions: fn(sys::LiteRtOptions);
    LiteRtSetOptionsHardwareAccelerators: fn(sys::LiteRtOptions, sys::LiteRtHwAcceleratorSet)
        -> sys::LiteRtStatus;
    LiteRtCreateOpaqueOptions: fn(
        *const c_char,
        *mut c_void,
        Option<unsafe extern "C" fn(*mut c_void)>,
        *mut sys::LiteRtOpaqueOptions,
    ) -> sys::LiteRtStatus;
    LiteRtDestroyOpaqueOptions: fn(sys::LiteRtOpaqueOptions);
    LiteRtAddOpaqueOptions: fn(sys::LiteRtOptions, sys::LiteRtOpaqueOptions) -> sys::LiteRtStatus;
    LiteRtCreateCompiledModel: fn(
        sys::LiteRtEnvironment,
        sys::LiteRtModel,
        sys::LiteRtOptions,
        *mut sys::LiteRtCompiledModel,
    ) -> sys::LiteRtStatus;
    LiteRtDestroyCompiledModel: fn(sys::LiteRtCompiledModel);
    LiteRtGetCompiledModelInputBufferRequirements: fn(
        sys::LiteRtCompiledModel,
        sys::LiteRtParamIndex,
        sys::LiteRtParamIndex,
        *mut sys::LiteRtTensorBufferRequirements,
    ) -> sys::LiteRtStatus;
    LiteRtGetCompiledModelOutputBufferRequirements: fn(
        sys::LiteRtCompiledModel,
        sys::LiteRtParamIndex,
        sys::LiteRtParamIndex,
        *mut sys::LiteRtTensorBufferRequirements,
    ) -> sys::LiteRtStatus;
    LiteRtGetCompiledModelOutputTensorLayouts: fn(
        sys::LiteRtCompiledModel,
        sys::LiteRtParamIndex,
        usize,
        *mut sys::LiteRtLayout,
        bool,
    ) -> sys::LiteRtStatus;
    LiteRtCreateManagedTensorBufferFromRequirements: fn(
        sys::LiteRtEnvironment,
        *const sys::LiteRtRankedTensorType,
        sys::LiteRtTensorBufferRequirements,
        *mut sys::LiteRtTensorBuffer,
    ) -> sys::LiteRtStatus;
    LiteRtDestroyTensorBuffer: fn(sys::LiteRtTensorBuffer);
    LiteRtGetTensorBufferSize: fn(sys::LiteRtTensorBuffer, *mut usize) -> sys::LiteRtStatus;
    LiteRtLockTensorBuffer: fn(
        sys::LiteRtTensorBuffer,
        *mut *mut c_void,
        sys::LiteRtTensorBufferLockMode,
    ) -> sys::LiteRtStatus;
    LiteRtUnlockTensorBuffer: fn(sys::LiteRtTensorBuffer) -> sys::LiteRtStatus;
    LiteRtRunCompiledModel: fn(
        sys::LiteRtCompiledModel,
        sys::LiteRtParamIndex,
        usize,
        *mut sys::LiteRtTensorBuffer,
        usize,
        *mut sys::LiteRtTensorBuffer,
    ) -> sys::LiteRtStatus;
}

impl Api {
    /// `Ok` for `kLiteRtStatusOk`, else `what` with the status.
    pub(crate) fn check(&self, status: sys::LiteRtStatus, what: &str) -> Result<(), String> {
        if status == sys::kLiteRtStatusOk {
            Ok(())
        } else {
            Err(format!("{what} ({})", describe(status)))
        }
    }
}

/// A status in LiteRT's words (`libLiteRt.so` does not export `LiteRtGetStatusString`).
fn describe(status: sys::LiteRtStatus) -> String {
    let name = match status {
        sys::kLiteRtStatusErrorInvalidArgument => "invalid argument",
        sys::kLiteRtStatusErrorMemoryAllocationFailure => "memory allocation failure",
        sys::kLiteRtStatusErrorRuntimeFailure => "runtime failure",
        sys::kLiteRtStatusErrorUnsupported => "unsupported",
        sys::kLiteRtStatusErrorNotFound => "not found",
        sys::kLiteRtStatusErrorWrongVersion => "wrong version",
        sys::kLiteRtStatusErrorFileIO => "file I/O error",
        sys::kLiteRtStatusErrorInvalidFlatbuffer => "invalid flatbuffer",
        sys::kLiteRtStatusErrorDynamicLoading => "dynamic loading error",
        sys::kLiteRtStatusErrorCompilation => "compilation error",
        _ => return format!("LiteRT status {status}"),
    };
    format!("LiteRT status {status}: {name}")
}
