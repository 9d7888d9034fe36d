//! The FMI 3.0 side of [`Instance`]: instantiation with the FMI 3.0 logger, and every
//! call through the fmi3 functions behind the same Real, Integer, Boolean and String
//! methods as FMI 2.0. Float32 reads as Real; the integer types and Enumerations read as
//! Integer, 64 bits wide (a UInt64 above 2^63 - 1, or a value that does not fit the
//! variable's type when set, is an error, not a wrap); Binary reads as hexadecimal text.
//! An array element is read from, and written into, its whole array; before
//! initialization, when the FMU may not be read, the rest of the array is what was written
//! before or the description's start values.

use super::super::binding3::Binding3;
use super::super::description::{Fmi3Type, Fmi3Value, ScalarVariable};
use super::super::log::{LogSink, push};
use super::{Api, EventUpdate, FmuError, Instance, Kind, MAX_EVENT_ITERATIONS};
use std::collections::HashMap;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Where each value reference's value is, its variable's name for messages, and the
/// start values of the arrays.
#[derive(Debug, Default)]
pub struct Slots {
    by_vr: HashMap<u32, (Fmi3Value, Arc<str>)>,
    /// Each array's start values element by element, as the description writes them
    /// (`None` for an element without one), by the array's value reference.
    starts: HashMap<u32, Vec<Option<String>>>,
}

impl Slots {
    /// The slots of an FMI 3.0 description's (expanded) variables.
    pub fn new(variables: &[ScalarVariable]) -> Self {
        let mut slots = Slots::default();
        for var in variables {
            let Some(v) = var.fmi3 else { continue };
            slots
                .by_vr
                .insert(var.value_reference, (v, var.name.as_str().into()));
            if v.elements > 1 {
                let starts =
                    (slots.starts.entry(v.value_reference)).or_insert_with(|| vec![None; v.elements]);
                starts[v.element] = var.start.clone();
            }
        }
        slots
    }
}

/// A whole variable a setter writes: its slot, its name and every element.
type Whole<'a, T> = (Fmi3Value, &'a str, Vec<T>);

/// The slots and elements of written variables, to stage once their names are no longer needed.
fn unnamed<T>(wholes: Vec<Whole<'_, T>>) -> Vec<(Fmi3Value, Vec<T>)> {
    wholes.into_iter().map(|(v, _, all)| (v, all)).collect()
}

/// `fmi3LogMessageCallback`: the message is plain text, handed to the instance's sink.
unsafe extern "C" fn log_message(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: `env` is the instance's `LogSink`; the strings are the FMU's, or null.
    unsafe { push(env, "fmi3", std::ptr::null(), status, category, message) }
}

/// Reads the whole array (or scalar) `$v` with the getter `$f` into a `Vec<$t>`.
macro_rules! read {
    ($self:ident, $f:ident, $t:ty, $v:expr, $name:literal) => {{
        let mut buf = vec![<$t>::default(); $v.elements];
        let b = $self.b3();
        // SAFETY: `buf` holds every element of the one variable asked for.
        $self.invoke($name, true, || unsafe {
            (b.common.$f)(
                $self.component,
                &$v.value_reference,
                1,
                buf.as_mut_ptr(),
                buf.len(),
            )
        })?;
        buf
    }};
}

/// Writes the whole array (or scalar) `$v` from the slice `$buf` with the setter `$f`.
macro_rules! write {
    ($self:ident, $f:ident, $buf:expr, $v:expr, $name:literal) => {{
        let buf = $buf;
        let b = $self.b3();
        // SAFETY: `buf` holds every element of the one variable written.
        $self.invoke($name, true, || unsafe {
            (b.common.$f)($self.component, &$v.value_reference, 1, buf.as_ptr(), buf.len())
        })?;
    }};
}

/// An `xs:boolean` as the description writes it.
fn xml_boolean(text: &str) -> Option<bool> {
    match text.trim() {
        "true" | "1" => Some(true),
        "false" | "0" => Some(false),
        _ => None,
    }
}

/// Converts every element of an integer array to the setter's type, or says which does
/// not fit.
fn narrow<T: TryFrom<i64>>(values: &[i64], ty: Fmi3Type, name: &str) -> Result<Vec<T>, String> {
    values
        .iter()
        .map(|&x| {
            T::try_from(x)
                .map_err(|_| format!("{x} is outside the range of the {} variable '{name}'", ty.name()))
        })
        .collect()
}

impl Instance {
    /// Instantiates through an FMI 3.0 library; `resources` is the resources directory.
    #[allow(clippy::too_many_arguments)]
    pub(in crate::fmu) fn new3(
        label: Arc<str>,
        binding: Arc<Binding3>,
        slots: Arc<Slots>,
        kind: Kind,
        name: &str,
        token: &str,
        resources: &str,
        live: Arc<AtomicUsize>,
    ) -> Result<Self, FmuError> {
        let sink = Box::<LogSink>::default();
        let env = &*sink as *const LogSink as *mut c_void;
        let cstr = |s: &str| {
            CString::new(s).map_err(|_| FmuError::Variable {
                fmu: label.to_string(),
                reason: format!("{s:?} contains a NUL byte"),
            })
        };
        // FMI 3.0 passes the resources as a native path with a trailing separator.
        let (name_c, token_c, res_c) = (cstr(name)?, cstr(token)?, cstr(&format!("{resources}/"))?);
        super::super::foreign::install();
        let function = match kind {
            Kind::CoSimulation => "fmi3InstantiateCoSimulation",
            Kind::ModelExchange => "fmi3InstantiateModelExchange",
        };
        let call = super::super::foreign::Call::enter(function, &label);
        // SAFETY: all pointers are valid NUL-terminated strings, the live sink, or null
        // where the standard allows it (no intermediate update, no required variables).
        let component = unsafe {
            match kind {
                Kind::CoSimulation => (binding.cs.as_ref().expect("CS resolved").instantiate)(
                    name_c.as_ptr(),
                    token_c.as_ptr(),
                    res_c.as_ptr(),
                    false,
                    false,
                    false,
                    false,
                    std::ptr::null(),
                    0,
                    env,
                    log_message,
                    std::ptr::null(),
                ),
                Kind::ModelExchange => (binding.me.as_ref().expect("ME resolved").instantiate)(
                    name_c.as_ptr(),
                    token_c.as_ptr(),
                    res_c.as_ptr(),
                    false,
                    false,
                    env,
                    log_message,
                ),
            }
        };
        drop(call);
        if component.is_null() {
            return Err(FmuError::Null {
                fmu: label.to_string(),
                function,
                log: sink.take(),
            });
        }
        live.fetch_add(1, Ordering::SeqCst);
        Ok(Instance {
            label,
            api: Api::V3(binding, slots),
            component,
            kind,
            _callbacks: None,
            sink,
            live,
            time: 0.0,
            stop: None,
            staged: Some(HashMap::new()),
        })
    }

    fn b3(&self) -> &Binding3 {
        match &self.api {
            Api::V3(b, _) => b,
            Api::V2(_) => unreachable!("an FMI 3.0 call on an FMI 2.0 instance"),
        }
    }

    fn slots(&self) -> &Slots {
        match &self.api {
            Api::V3(_, slots) => slots,
            Api::V2(_) => unreachable!("an FMI 3.0 call on an FMI 2.0 instance"),
        }
    }

    /// Where `vr`'s value is, and its variable's name.
    fn slot(&self, vr: u32) -> Result<(Fmi3Value, &str), FmuError> {
        (self.slots().by_vr.get(&vr))
            .map(|(v, n)| (*v, &**n))
            .ok_or_else(|| FmuError::Variable {
                fmu: self.label.to_string(),
                reason: format!("no variable has the value reference {vr}"),
            })
    }

    fn mismatch(&self, name: &str, ty: Fmi3Type, as_what: &str) -> FmuError {
        FmuError::Variable {
            fmu: self.label.to_string(),
            reason: format!("'{name}' is a {} variable, not {as_what}", ty.name()),
        }
    }

    fn out_of_range(&self, reason: String) -> FmuError {
        FmuError::Variable {
            fmu: self.label.to_string(),
            reason,
        }
    }

    fn me3(&self) -> &super::super::binding3::ModelExchange3 {
        self.b3()
            .me
            .as_ref()
            .expect("instance created for Model Exchange")
    }

    pub(super) fn set_debug_logging3(&mut self, on: bool) -> Result<(), FmuError> {
        let b = self.b3();
        // SAFETY: `component` is live; zero categories means all.
        self.invoke("fmi3SetDebugLogging", false, || unsafe {
            (b.common.set_debug_logging)(self.component, on, 0, std::ptr::null())
        })
        .map(drop)
    }

    pub(super) fn enter_initialization_mode3(&mut self) -> Result<(), FmuError> {
        let (b, start, stop) = (self.b3(), self.time, self.stop);
        // SAFETY: `component` is live.
        self.invoke("fmi3EnterInitializationMode", false, || unsafe {
            (b.common.enter_initialization_mode)(
                self.component,
                false,
                0.0,
                start,
                stop.is_some(),
                stop.unwrap_or(0.0),
            )
        })?;
        self.staged = None;
        Ok(())
    }

    pub(super) fn exit_initialization_mode3(&mut self) -> Result<(), FmuError> {
        let b = self.b3();
        // SAFETY: `component` is live.
        self.invoke("fmi3ExitInitializationMode", false, || unsafe {
            (b.common.exit_initialization_mode)(self.component)
        })
        .map(drop)
    }

    pub(super) fn terminate3(&mut self) -> Result<(), FmuError> {
        let b = self.b3();
        // SAFETY: `component` is live.
        self.invoke("fmi3Terminate", true, || unsafe {
            (b.common.terminate)(self.component)
        })
        .map(drop)
    }

    pub(super) fn reset3(&mut self) -> Result<(), FmuError> {
        let b = self.b3();
        // SAFETY: `component` is live.
        let reset = self.invoke("fmi3Reset", false, || unsafe { (b.common.reset)(self.component) });
        self.time = 0.0;
        self.staged = Some(HashMap::new());
        reset.map(drop)
    }

    /// The elements of the array `v` before some of them are written: until initialization
    /// (when an FMI 3.0 FMU may not be read) the values written so far or else the
    /// description's start values, parsed by `parse`; otherwise, or where an element has
    /// no start value, what `read` gets from the FMU.
    fn base<T>(
        &self,
        v: Fmi3Value,
        parse: impl Fn(&str) -> Option<T>,
        read: impl FnOnce() -> Result<Vec<T>, FmuError>,
    ) -> Result<Vec<T>, FmuError> {
        let slots = self.slots();
        let known = (self.staged.as_ref())
            .and_then(|staged| {
                staged
                    .get(&v.value_reference)
                    .or_else(|| slots.starts.get(&v.value_reference))
            })
            .and_then(|texts| {
                (texts.iter())
                    .map(|t| t.as_deref().and_then(&parse))
                    .collect::<Option<Vec<T>>>()
            });
        match known {
            Some(values) if values.len() == v.elements => Ok(values),
            _ => read(),
        }
    }

    /// Keeps the array `v` as just written while it cannot be read back (see [`Self::base`]).
    fn stage<T: ToString>(&mut self, v: Fmi3Value, values: &[T]) {
        if let Some(staged) = &mut self.staged
            && v.elements > 1
        {
            staged.insert(
                v.value_reference,
                values.iter().map(|x| Some(x.to_string())).collect(),
            );
        }
    }

    /// Every element of a Float32 or Float64 variable.
    fn floats(&self, v: Fmi3Value, name: &str) -> Result<Vec<f64>, FmuError> {
        Ok(match v.ty {
            Fmi3Type::Float64 => read!(self, get_float64, f64, v, "fmi3GetFloat64"),
            Fmi3Type::Float32 => (read!(self, get_float32, f32, v, "fmi3GetFloat32").into_iter())
                .map(f64::from)
                .collect(),
            ty => return Err(self.mismatch(name, ty, "a Real")),
        })
    }

    /// Whether every one of `vrs` is a Float64 scalar, which one call reads or writes.
    fn all_scalar64(&self, vrs: &[u32]) -> bool {
        vrs.iter().all(|vr| {
            self.slot(*vr)
                .is_ok_and(|(v, _)| v.ty == Fmi3Type::Float64 && v.elements == 1 && v.value_reference == *vr)
        })
    }

    /// The whole variables behind `vrs` with `values` put into their elements, each
    /// variable taken once, in the order first named: its slot, its name and every
    /// element (an array's others from `base`; a scalar's one element is its new value).
    fn with_elements<T: Clone>(
        &self,
        vrs: &[u32],
        values: &[T],
        base: impl Fn(Fmi3Value, &str) -> Result<Vec<T>, FmuError>,
    ) -> Result<Vec<Whole<'_, T>>, FmuError> {
        let mut wholes: Vec<Whole<'_, T>> = Vec::new();
        for (vr, x) in vrs.iter().zip(values) {
            let (v, name) = self.slot(*vr)?;
            let k = match wholes
                .iter()
                .position(|(w, _, _)| w.value_reference == v.value_reference)
            {
                Some(k) => k,
                None => {
                    let all = match v.elements > 1 {
                        true => base(v, name)?,
                        false => vec![x.clone()],
                    };
                    wholes.push((v, name, all));
                    wholes.len() - 1
                }
            };
            wholes[k].2[v.element] = x.clone();
        }
        Ok(wholes)
    }

    pub(super) fn get_real3(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), FmuError> {
        assert_eq!(vrs.len(), values.len());
        if self.all_scalar64(vrs) {
            let b = self.b3();
            // SAFETY: both buffers have `vrs.len()` elements, one per scalar.
            return self
                .invoke("fmi3GetFloat64", true, || unsafe {
                    (b.common.get_float64)(
                        self.component,
                        vrs.as_ptr(),
                        vrs.len(),
                        values.as_mut_ptr(),
                        vrs.len(),
                    )
                })
                .map(drop);
        }
        values.copy_from_slice(&self.elements(vrs, |v, name| self.floats(v, name))?);
        Ok(())
    }

    pub(super) fn set_real3(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmuError> {
        assert_eq!(vrs.len(), values.len());
        if self.all_scalar64(vrs) {
            let b = self.b3();
            // SAFETY: both buffers have `vrs.len()` elements, one per scalar.
            return self
                .invoke("fmi3SetFloat64", true, || unsafe {
                    (b.common.set_float64)(
                        self.component,
                        vrs.as_ptr(),
                        vrs.len(),
                        values.as_ptr(),
                        vrs.len(),
                    )
                })
                .map(drop);
        }
        // Each array is read once, takes its new elements, and is written once.
        let arrays = self.with_elements(vrs, values, |v, name| {
            self.base(v, |t| t.trim().parse().ok(), || self.floats(v, name))
        })?;
        for (v, name, all) in &arrays {
            let (v, name) = (*v, *name);
            match v.ty {
                Fmi3Type::Float64 => write!(self, set_float64, all, v, "fmi3SetFloat64"),
                Fmi3Type::Float32 => {
                    let narrow: Vec<f32> = all.iter().map(|&x| x as f32).collect();
                    write!(self, set_float32, &narrow, v, "fmi3SetFloat32")
                }
                ty => return Err(self.mismatch(name, ty, "a Real")),
            }
        }
        for (v, all) in unnamed(arrays) {
            self.stage(v, &all);
        }
        Ok(())
    }

    /// Every element of an integer or Enumeration variable.
    fn integers(&self, v: Fmi3Value, name: &str) -> Result<Vec<i64>, FmuError> {
        use Fmi3Type::{Enumeration, Int8, Int16, Int32, Int64, UInt8, UInt16, UInt32, UInt64};
        let wide = |x: u64| i64::try_from(x);
        Ok(match v.ty {
            Int8 => read!(self, get_int8, i8, v, "fmi3GetInt8")
                .into_iter()
                .map(i64::from)
                .collect(),
            UInt8 => read!(self, get_uint8, u8, v, "fmi3GetUInt8")
                .into_iter()
                .map(i64::from)
                .collect(),
            Int16 => read!(self, get_int16, i16, v, "fmi3GetInt16")
                .into_iter()
                .map(i64::from)
                .collect(),
            UInt16 => read!(self, get_uint16, u16, v, "fmi3GetUInt16")
                .into_iter()
                .map(i64::from)
                .collect(),
            Int32 => read!(self, get_int32, i32, v, "fmi3GetInt32")
                .into_iter()
                .map(i64::from)
                .collect(),
            UInt32 => read!(self, get_uint32, u32, v, "fmi3GetUInt32")
                .into_iter()
                .map(i64::from)
                .collect(),
            Int64 | Enumeration => read!(self, get_int64, i64, v, "fmi3GetInt64"),
            UInt64 => (read!(self, get_uint64, u64, v, "fmi3GetUInt64").into_iter())
                .map(|x| {
                    wide(x).map_err(|_| {
                        self.out_of_range(format!(
                            "'{name}' is {x}, beyond the 64-bit signed range fmusyn reads"
                        ))
                    })
                })
                .collect::<Result<_, _>>()?,
            ty => return Err(self.mismatch(name, ty, "an Integer")),
        })
    }

    /// The elements `vrs` name, each variable read once by `read` (every element of it)
    /// however many of its elements are asked for.
    fn elements<T: Clone>(
        &self,
        vrs: &[u32],
        read: impl Fn(Fmi3Value, &str) -> Result<Vec<T>, FmuError>,
    ) -> Result<Vec<T>, FmuError> {
        let mut read_so_far: Vec<(u32, Vec<T>)> = Vec::new();
        vrs.iter()
            .map(|vr| {
                let (v, name) = self.slot(*vr)?;
                let k = match read_so_far.iter().position(|(r, _)| *r == v.value_reference) {
                    Some(k) => k,
                    None => {
                        read_so_far.push((v.value_reference, read(v, name)?));
                        read_so_far.len() - 1
                    }
                };
                Ok(read_so_far[k].1[v.element].clone())
            })
            .collect()
    }

    pub(super) fn get_integer3(&mut self, vrs: &[u32], values: &mut [i64]) -> Result<(), FmuError> {
        assert_eq!(vrs.len(), values.len());
        values.copy_from_slice(&self.elements(vrs, |v, name| self.integers(v, name))?);
        Ok(())
    }

    pub(super) fn set_integer3(&mut self, vrs: &[u32], values: &[i64]) -> Result<(), FmuError> {
        use Fmi3Type::{Enumeration, Int8, Int16, Int32, Int64, UInt8, UInt16, UInt32, UInt64};
        assert_eq!(vrs.len(), values.len());
        let wholes = self.with_elements(vrs, values, |v, name| {
            self.base(v, |t| t.trim().parse().ok(), || self.integers(v, name))
        })?;
        for (v, name, all) in &wholes {
            let (v, name) = (*v, *name);
            let err = |e: String| self.out_of_range(e);
            match v.ty {
                Int8 => write!(
                    self,
                    set_int8,
                    narrow::<i8>(all, v.ty, name).map_err(err)?,
                    v,
                    "fmi3SetInt8"
                ),
                UInt8 => write!(
                    self,
                    set_uint8,
                    narrow::<u8>(all, v.ty, name).map_err(err)?,
                    v,
                    "fmi3SetUInt8"
                ),
                Int16 => write!(
                    self,
                    set_int16,
                    narrow::<i16>(all, v.ty, name).map_err(err)?,
                    v,
                    "fmi3SetInt16"
                ),
                UInt16 => write!(
                    self,
                    set_uint16,
                    narrow::<u16>(all, v.ty, name).map_err(err)?,
                    v,
                    "fmi3SetUInt16"
                ),
                Int32 => write!(
                    self,
                    set_int32,
                    narrow::<i32>(all, v.ty, name).map_err(err)?,
                    v,
                    "fmi3SetInt32"
                ),
                UInt32 => write!(
                    self,
                    set_uint32,
                    narrow::<u32>(all, v.ty, name).map_err(err)?,
                    v,
                    "fmi3SetUInt32"
                ),
                Int64 | Enumeration => write!(self, set_int64, all, v, "fmi3SetInt64"),
                UInt64 => write!(
                    self,
                    set_uint64,
                    narrow::<u64>(all, v.ty, name).map_err(err)?,
                    v,
                    "fmi3SetUInt64"
                ),
                ty => return Err(self.mismatch(name, ty, "an Integer")),
            }
        }
        for (v, all) in unnamed(wholes) {
            self.stage(v, &all);
        }
        Ok(())
    }

    fn booleans(&self, v: Fmi3Value, name: &str) -> Result<Vec<bool>, FmuError> {
        match v.ty {
            Fmi3Type::Boolean => Ok(read!(self, get_boolean, bool, v, "fmi3GetBoolean")),
            ty => Err(self.mismatch(name, ty, "a Boolean")),
        }
    }

    pub(super) fn get_boolean3(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<(), FmuError> {
        assert_eq!(vrs.len(), values.len());
        values.copy_from_slice(&self.elements(vrs, |v, name| self.booleans(v, name))?);
        Ok(())
    }

    pub(super) fn set_boolean3(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), FmuError> {
        assert_eq!(vrs.len(), values.len());
        let wholes = self.with_elements(vrs, values, |v, name| {
            self.base(v, xml_boolean, || self.booleans(v, name))
        })?;
        for (v, _, all) in &wholes {
            write!(self, set_boolean, all, *v, "fmi3SetBoolean");
        }
        for (v, all) in unnamed(wholes) {
            self.stage(v, &all);
        }
        Ok(())
    }

    /// Every element of a String variable, or of a Binary one as hexadecimal text.
    fn texts(&self, v: Fmi3Value, name: &str) -> Result<Vec<String>, FmuError> {
        let b = self.b3();
        let mut ptrs: Vec<*const u8> = vec![std::ptr::null(); v.elements];
        let copy = |p: *const u8, n: Option<usize>| -> String {
            match (p.is_null(), n) {
                (true, _) => String::new(),
                // SAFETY: the FMU returned `n` bytes at `p`, valid until its next call.
                (false, Some(n)) => unsafe { std::slice::from_raw_parts(p, n) }
                    .iter()
                    .map(|byte| format!("{byte:02x}"))
                    .collect(),
                // SAFETY: a NUL-terminated string, valid until the FMU's next call.
                (false, None) => unsafe { CStr::from_ptr(p.cast()) }.to_string_lossy().into_owned(),
            }
        };
        match v.ty {
            Fmi3Type::String => {
                // SAFETY: `ptrs` has a slot per element.
                self.invoke("fmi3GetString", true, || unsafe {
                    (b.common.get_string)(
                        self.component,
                        &v.value_reference,
                        1,
                        ptrs.as_mut_ptr().cast(),
                        ptrs.len(),
                    )
                })?;
                Ok(ptrs.iter().map(|&p| copy(p, None)).collect())
            }
            Fmi3Type::Binary => {
                let mut sizes = vec![0usize; v.elements];
                // SAFETY: `sizes` and `ptrs` have a slot per element.
                self.invoke("fmi3GetBinary", true, || unsafe {
                    (b.common.get_binary)(
                        self.component,
                        &v.value_reference,
                        1,
                        sizes.as_mut_ptr(),
                        ptrs.as_mut_ptr(),
                        ptrs.len(),
                    )
                })?;
                Ok(ptrs.iter().zip(&sizes).map(|(&p, &n)| copy(p, Some(n))).collect())
            }
            ty => Err(self.mismatch(name, ty, "a String")),
        }
    }

    pub(super) fn get_string3(&mut self, vrs: &[u32]) -> Result<Vec<String>, FmuError> {
        self.elements(vrs, |v, name| self.texts(v, name))
    }

    pub(super) fn set_string3(&mut self, vrs: &[u32], values: &[&str]) -> Result<(), FmuError> {
        assert_eq!(vrs.len(), values.len());
        let owned: Vec<String> = values.iter().map(|x| x.to_string()).collect();
        let wholes = self.with_elements(vrs, &owned, |v, name| {
            self.base(v, |t| Some(t.to_owned()), || self.texts(v, name))
        })?;
        for (v, name, all) in &wholes {
            let (v, name) = (*v, *name);
            let b = self.b3();
            if v.ty == Fmi3Type::Binary {
                let bytes = all
                    .iter()
                    .map(|h| {
                        hex_bytes(h).ok_or_else(|| {
                            self.out_of_range(format!(
                                "{h:?} for the Binary variable '{name}' is not hexadecimal bytes"
                            ))
                        })
                    })
                    .collect::<Result<Vec<Vec<u8>>, _>>()?;
                let sizes: Vec<usize> = bytes.iter().map(Vec::len).collect();
                let ptrs: Vec<*const u8> = bytes.iter().map(|b| b.as_ptr()).collect();
                // SAFETY: a size and a pointer per element; the bytes outlive the call.
                self.invoke("fmi3SetBinary", true, || unsafe {
                    (b.common.set_binary)(
                        self.component,
                        &v.value_reference,
                        1,
                        sizes.as_ptr(),
                        ptrs.as_ptr(),
                        ptrs.len(),
                    )
                })?;
            } else if v.ty == Fmi3Type::String {
                let owned = all
                    .iter()
                    .map(|s| {
                        CString::new(s.as_str())
                            .map_err(|_| self.out_of_range(format!("the string {s:?} contains a NUL byte")))
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                let ptrs: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
                // SAFETY: a pointer per element; the strings outlive the call.
                self.invoke("fmi3SetString", true, || unsafe {
                    (b.common.set_string)(self.component, &v.value_reference, 1, ptrs.as_ptr(), ptrs.len())
                })?;
            } else {
                return Err(self.mismatch(name, v.ty, "a String"));
            }
        }
        for (v, all) in unnamed(wholes) {
            self.stage(v, &all);
        }
        Ok(())
    }

    /// `fmi3GetDirectionalDerivative` over Float64 scalars (what [`crate::linearize`]
    /// asks for when the FMU provides it and has no real arrays).
    pub(super) fn get_directional_derivative3(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<(), FmuError> {
        assert_eq!(knowns.len(), dv_known.len());
        assert_eq!(unknowns.len(), dv_unknown.len());
        for vr in unknowns.iter().chain(knowns) {
            let (v, name) = self.slot(*vr)?;
            if v.ty != Fmi3Type::Float64 || v.elements != 1 {
                return Err(self.mismatch(name, v.ty, "a Float64 scalar, as directional derivatives need"));
            }
        }
        let b = self.b3();
        // SAFETY: each buffer has the length passed beside it.
        self.invoke("fmi3GetDirectionalDerivative", true, || unsafe {
            (b.common.get_directional_derivative)(
                self.component,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                dv_known.as_ptr(),
                dv_known.len(),
                dv_unknown.as_mut_ptr(),
                dv_unknown.len(),
            )
        })
        .map(drop)
    }

    pub(super) fn do_step3(&mut self, h: f64) -> Result<(), FmuError> {
        let b = self.b3();
        let cs = b.cs.as_ref().expect("instance created for Co-Simulation");
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
        // SAFETY: every out-parameter is valid; no FMU state was set before the step.
        self.invoke("fmi3DoStep", true, || unsafe {
            (cs.do_step)(
                self.component,
                self.time,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        })?;
        if terminate {
            return Err(FmuError::Variable {
                fmu: self.label.to_string(),
                reason: format!(
                    "fmi3DoStep at t = {} asks to end the simulation (terminateSimulation)",
                    self.time
                ),
            });
        }
        self.time += h;
        Ok(())
    }

    pub(super) fn enter_event_mode3(&mut self) -> Result<(), FmuError> {
        let me = self.me3();
        // SAFETY: `component` is live.
        self.invoke("fmi3EnterEventMode", true, || unsafe {
            (me.enter_event_mode)(self.component)
        })
        .map(drop)
    }

    pub(super) fn update_discrete_states3(&mut self) -> Result<EventUpdate, FmuError> {
        let mut update = EventUpdate::default();
        for _ in 0..MAX_EVENT_ITERATIONS {
            let (mut again, mut terminate, mut nominals, mut states, mut next_defined, mut next) =
                (false, false, false, false, false, 0.0);
            let me = self.me3();
            // SAFETY: every out-parameter is valid.
            self.invoke("fmi3UpdateDiscreteStates", true, || unsafe {
                (me.update_discrete_states)(
                    self.component,
                    &mut again,
                    &mut terminate,
                    &mut nominals,
                    &mut states,
                    &mut next_defined,
                    &mut next,
                )
            })?;
            update.terminate |= terminate;
            update.states_changed |= states;
            update.nominals_changed |= nominals;
            update.next_event_time = next_defined.then_some(next);
            if !again || update.terminate {
                return Ok(update);
            }
        }
        Err(FmuError::Variable {
            fmu: self.label.to_string(),
            reason: format!(
                "the event iteration at t = {} did not settle in {MAX_EVENT_ITERATIONS} rounds of fmi3UpdateDiscreteStates",
                self.time
            ),
        })
    }

    pub(super) fn set_time3(&mut self, t: f64) -> Result<(), FmuError> {
        self.time = t;
        let me = self.me3();
        // SAFETY: `component` is live.
        self.invoke("fmi3SetTime", true, || unsafe {
            (me.set_time)(self.component, t)
        })
        .map(drop)
    }

    pub(super) fn get_event_indicators3(&mut self, z: &mut [f64]) -> Result<(), FmuError> {
        let me = self.me3();
        // SAFETY: `z` has `z.len()` elements.
        self.invoke("fmi3GetEventIndicators", true, || unsafe {
            (me.get_event_indicators)(self.component, z.as_mut_ptr(), z.len())
        })
        .map(drop)
    }

    pub(super) fn get_nominals3(&mut self, nominals: &mut [f64]) -> Result<(), FmuError> {
        let me = self.me3();
        // SAFETY: `nominals` has `nominals.len()` elements.
        self.invoke("fmi3GetNominalsOfContinuousStates", true, || unsafe {
            (me.get_nominals_of_continuous_states)(self.component, nominals.as_mut_ptr(), nominals.len())
        })
        .map(drop)
    }

    pub(super) fn completed_integrator_step3(&mut self) -> Result<(bool, bool), FmuError> {
        let (mut enter, mut terminate) = (false, false);
        let me = self.me3();
        // SAFETY: both out-parameters are valid; no FMU state was set before the step.
        self.invoke("fmi3CompletedIntegratorStep", true, || unsafe {
            (me.completed_integrator_step)(self.component, true, &mut enter, &mut terminate)
        })?;
        Ok((enter, terminate))
    }

    pub(super) fn enter_continuous_time_mode3(&mut self) -> Result<(), FmuError> {
        let me = self.me3();
        // SAFETY: `component` is live.
        self.invoke("fmi3EnterContinuousTimeMode", true, || unsafe {
            (me.enter_continuous_time_mode)(self.component)
        })
        .map(drop)
    }

    pub(super) fn get_continuous_states3(&mut self, x: &mut [f64]) -> Result<(), FmuError> {
        let me = self.me3();
        // SAFETY: `x` has `x.len()` elements.
        self.invoke("fmi3GetContinuousStates", true, || unsafe {
            (me.get_continuous_states)(self.component, x.as_mut_ptr(), x.len())
        })
        .map(drop)
    }

    pub(super) fn set_continuous_states3(&mut self, x: &[f64]) -> Result<(), FmuError> {
        let me = self.me3();
        // SAFETY: `x` has `x.len()` elements.
        self.invoke("fmi3SetContinuousStates", true, || unsafe {
            (me.set_continuous_states)(self.component, x.as_ptr(), x.len())
        })
        .map(drop)
    }

    pub(super) fn get_derivatives3(&mut self, dx: &mut [f64]) -> Result<(), FmuError> {
        let me = self.me3();
        // SAFETY: `dx` has `dx.len()` elements.
        self.invoke("fmi3GetContinuousStateDerivatives", true, || unsafe {
            (me.get_derivatives)(self.component, dx.as_mut_ptr(), dx.len())
        })
        .map(drop)
    }
}

/// The bytes of hexadecimal text (two digits a byte), or `None`.
fn hex_bytes(text: &str) -> Option<Vec<u8>> {
    let text = text.trim();
    if !text.len().is_multiple_of(2) || !text.is_ascii() {
        return None;
    }
    (0..text.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&text[i..i + 2], 16).ok())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::{hex_bytes, narrow};
    use crate::fmu::Fmi3Type;

    #[test]
    fn hex_text_and_narrowing_refuse_what_does_not_fit() {
        assert_eq!(hex_bytes("00ff10"), Some(vec![0, 255, 16]));
        assert_eq!(hex_bytes(""), Some(vec![]));
        assert_eq!(hex_bytes("abc"), None);
        assert_eq!(hex_bytes("zz"), None);
        assert_eq!(
            narrow::<u8>(&[1, 255], Fmi3Type::UInt8, "n").unwrap(),
            vec![1, 255]
        );
        let e = narrow::<u8>(&[256], Fmi3Type::UInt8, "n").unwrap_err();
        assert_eq!(e, "256 is outside the range of the UInt8 variable 'n'");
        assert!(narrow::<u64>(&[-1], Fmi3Type::UInt64, "n").is_err());
    }
}
