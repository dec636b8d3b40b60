//! The FMI 2.0 C functions, as a macro any crate can invoke for its own
//! models: [`export_fmi2!`](crate::export_fmi2) expands to the 44
//! `#[no_mangle]` functions of the standard, each a thin wrapper of its
//! body in [`calls`], with `fmi2Instantiate` looking models up in the
//! registry given. The library exports its own models (the `exports`
//! feature, on by default); a crate shipping other models depends on it
//! with `default-features = false`, so that the symbols exist once.

pub mod calls;

/// Exports the FMI 2.0 C functions for the models of `$registry`, a
/// constant expression of a [`Registry`](crate::fmi::framework::Registry)
/// (e.g. `Registry::new(&[&MODEL])` or the path of a static): defines the
/// module `fmi2_functions` and re-exports its functions. Invoke it once per
/// shared library, at the crate root.
#[macro_export]
macro_rules! export_fmi2 {
    ($registry:expr) => {
        #[doc(hidden)]
        static FMI2_REGISTRY: &$crate::fmi::framework::Registry = &$registry;

        /// The FMI 2.0 C functions of this library's models.
        #[allow(non_snake_case)]
        pub mod fmi2_functions {
            use $crate::fmi::exports::calls::{self, types::*};

            /// `fmi2GetTypesPlatform`.
            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                calls::get_types_platform()
            }

            /// `fmi2GetVersion`.
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                calls::get_version()
            }

            /// `fmi2Instantiate` of a model of the registry.
            ///
            /// # Safety
            ///
            /// The contract of [`calls::instantiate`].
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(
                instanceName: fmi2String,
                fmuType: fmi2Type,
                fmuGUID: fmi2String,
                fmuResourceLocation: fmi2String,
                functions: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                loggingOn: fmi2Boolean,
            ) -> fmi2Component {
                // SAFETY: the caller's contract, passed on unchanged.
                unsafe {
                    calls::instantiate(
                        super::FMI2_REGISTRY,
                        instanceName,
                        fmuType,
                        fmuGUID,
                        fmuResourceLocation,
                        functions,
                        visible,
                        loggingOn,
                    )
                }
            }

            $crate::export_fmi2!(@wrappers
                fmi2FreeInstance => free_instance(c: fmi2Component);
                fmi2SetDebugLogging => set_debug_logging(
                    c: fmi2Component,
                    loggingOn: fmi2Boolean,
                    nCategories: usize,
                    categories: *const fmi2String
                ) -> fmi2Status;
                fmi2SetupExperiment => setup_experiment(
                    c: fmi2Component,
                    toleranceDefined: fmi2Boolean,
                    tolerance: fmi2Real,
                    startTime: fmi2Real,
                    stopTimeDefined: fmi2Boolean,
                    stopTime: fmi2Real
                ) -> fmi2Status;
                fmi2EnterInitializationMode => enter_initialization_mode(
                    c: fmi2Component
                ) -> fmi2Status;
                fmi2ExitInitializationMode => exit_initialization_mode(
                    c: fmi2Component
                ) -> fmi2Status;
                fmi2Terminate => terminate(c: fmi2Component) -> fmi2Status;
                fmi2Reset => reset(c: fmi2Component) -> fmi2Status;
                fmi2GetReal => get_real(
                    c: fmi2Component,
                    vr: *const fmi2ValueReference,
                    nvr: usize,
                    value: *mut fmi2Real
                ) -> fmi2Status;
                fmi2GetInteger => get_integer(
                    c: fmi2Component,
                    vr: *const fmi2ValueReference,
                    nvr: usize,
                    value: *mut fmi2Integer
                ) -> fmi2Status;
                fmi2GetBoolean => get_boolean(
                    c: fmi2Component,
                    vr: *const fmi2ValueReference,
                    nvr: usize,
                    value: *mut fmi2Boolean
                ) -> fmi2Status;
                fmi2GetString => get_string(
                    c: fmi2Component,
                    vr: *const fmi2ValueReference,
                    nvr: usize,
                    value: *mut fmi2String
                ) -> fmi2Status;
                fmi2SetReal => set_real(
                    c: fmi2Component,
                    vr: *const fmi2ValueReference,
                    nvr: usize,
                    value: *const fmi2Real
                ) -> fmi2Status;
                fmi2SetInteger => set_integer(
                    c: fmi2Component,
                    vr: *const fmi2ValueReference,
                    nvr: usize,
                    value: *const fmi2Integer
                ) -> fmi2Status;
                fmi2SetBoolean => set_boolean(
                    c: fmi2Component,
                    vr: *const fmi2ValueReference,
                    nvr: usize,
                    value: *const fmi2Boolean
                ) -> fmi2Status;
                fmi2SetString => set_string(
                    c: fmi2Component,
                    vr: *const fmi2ValueReference,
                    nvr: usize,
                    value: *const fmi2String
                ) -> fmi2Status;
                fmi2GetFMUstate => get_fmu_state(
                    c: fmi2Component,
                    FMUstate: *mut fmi2FMUstate
                ) -> fmi2Status;
                fmi2SetFMUstate => set_fmu_state(
                    c: fmi2Component,
                    FMUstate: fmi2FMUstate
                ) -> fmi2Status;
                fmi2FreeFMUstate => free_fmu_state(
                    c: fmi2Component,
                    FMUstate: *mut fmi2FMUstate
                ) -> fmi2Status;
                fmi2SerializedFMUstateSize => serialized_fmu_state_size(
                    c: fmi2Component,
                    FMUstate: fmi2FMUstate,
                    size: *mut usize
                ) -> fmi2Status;
                fmi2SerializeFMUstate => serialize_fmu_state(
                    c: fmi2Component,
                    FMUstate: fmi2FMUstate,
                    serializedState: *mut fmi2Byte,
                    size: usize
                ) -> fmi2Status;
                fmi2DeSerializeFMUstate => deserialize_fmu_state(
                    c: fmi2Component,
                    serializedState: *const fmi2Byte,
                    size: usize,
                    FMUstate: *mut fmi2FMUstate
                ) -> fmi2Status;
                fmi2GetDirectionalDerivative => get_directional_derivative(
                    c: fmi2Component,
                    vUnknown_ref: *const fmi2ValueReference,
                    nUnknown: usize,
                    vKnown_ref: *const fmi2ValueReference,
                    nKnown: usize,
                    dvKnown: *const fmi2Real,
                    dvUnknown: *mut fmi2Real
                ) -> fmi2Status;
                fmi2SetRealInputDerivatives => set_real_input_derivatives(
                    c: fmi2Component,
                    vr: *const fmi2ValueReference,
                    nvr: usize,
                    order: *const fmi2Integer,
                    value: *const fmi2Real
                ) -> fmi2Status;
                fmi2GetRealOutputDerivatives => get_real_output_derivatives(
                    c: fmi2Component,
                    vr: *const fmi2ValueReference,
                    nvr: usize,
                    order: *const fmi2Integer,
                    value: *mut fmi2Real
                ) -> fmi2Status;
                fmi2DoStep => do_step(
                    c: fmi2Component,
                    currentCommunicationPoint: fmi2Real,
                    communicationStepSize: fmi2Real,
                    noSetFMUStatePriorToCurrentPoint: fmi2Boolean
                ) -> fmi2Status;
                fmi2CancelStep => cancel_step(c: fmi2Component) -> fmi2Status;
                fmi2GetStatus => get_status(
                    c: fmi2Component,
                    s: fmi2StatusKind,
                    value: *mut fmi2Status
                ) -> fmi2Status;
                fmi2GetRealStatus => get_real_status(
                    c: fmi2Component,
                    s: fmi2StatusKind,
                    value: *mut fmi2Real
                ) -> fmi2Status;
                fmi2GetIntegerStatus => get_integer_status(
                    c: fmi2Component,
                    s: fmi2StatusKind,
                    value: *mut fmi2Integer
                ) -> fmi2Status;
                fmi2GetBooleanStatus => get_boolean_status(
                    c: fmi2Component,
                    s: fmi2StatusKind,
                    value: *mut fmi2Boolean
                ) -> fmi2Status;
                fmi2GetStringStatus => get_string_status(
                    c: fmi2Component,
                    s: fmi2StatusKind,
                    value: *mut fmi2String
                ) -> fmi2Status;
                fmi2EnterEventMode => enter_event_mode(c: fmi2Component) -> fmi2Status;
                fmi2NewDiscreteStates => new_discrete_states(
                    c: fmi2Component,
                    fmi2eventInfo: *mut fmi2EventInfo
                ) -> fmi2Status;
                fmi2EnterContinuousTimeMode => enter_continuous_time_mode(
                    c: fmi2Component
                ) -> fmi2Status;
                fmi2CompletedIntegratorStep => completed_integrator_step(
                    c: fmi2Component,
                    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
                    enterEventMode: *mut fmi2Boolean,
                    terminateSimulation: *mut fmi2Boolean
                ) -> fmi2Status;
                fmi2SetTime => set_time(c: fmi2Component, time: fmi2Real) -> fmi2Status;
                fmi2SetContinuousStates => set_continuous_states(
                    c: fmi2Component,
                    x: *const fmi2Real,
                    nx: usize
                ) -> fmi2Status;
                fmi2GetDerivatives => get_derivatives(
                    c: fmi2Component,
                    derivatives: *mut fmi2Real,
                    nx: usize
                ) -> fmi2Status;
                fmi2GetEventIndicators => get_event_indicators(
                    c: fmi2Component,
                    eventIndicators: *mut fmi2Real,
                    ni: usize
                ) -> fmi2Status;
                fmi2GetContinuousStates => get_continuous_states(
                    c: fmi2Component,
                    x: *mut fmi2Real,
                    nx: usize
                ) -> fmi2Status;
                fmi2GetNominalsOfContinuousStates => get_nominals_of_continuous_states(
                    c: fmi2Component,
                    x_nominal: *mut fmi2Real,
                    nx: usize
                ) -> fmi2Status;
            );
        }
        pub use self::fmi2_functions::*;
    };
    (@wrappers $($name:ident => $body:ident($($arg:ident: $ty:ty),*) $(-> $ret:ty)?;)*) => {
        $(
            #[doc = concat!("`", stringify!($name), "`.")]
            ///
            /// # Safety
            ///
            #[doc = concat!("The contract of [`calls::", stringify!($body), "`].")]
            #[no_mangle]
            pub unsafe extern "C" fn $name($($arg: $ty),*) $(-> $ret)? {
                // SAFETY: the caller's contract, passed on unchanged.
                unsafe { calls::$body($($arg),*) }
            }
        )*
    };
}

#[cfg(feature = "exports")]
crate::export_fmi2!(crate::fmi::models::REGISTRY);
