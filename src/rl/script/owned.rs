//! [`Owned`]: a script value copied out of the interpreter or into it: the arguments and results
//! of a call, which cross into and out of an env's [`super::session::Session`] only this way.

use starlark::values::dict::{AllocDict, DictRef};
use starlark::values::float::StarlarkFloat;
use starlark::values::list::{AllocList, ListRef};
use starlark::values::tuple::{AllocTuple, TupleRef};
use starlark::values::{Heap, Value, ValueLike};

use super::lang::{self, NpRandom, SpaceValue};
use super::MAX_SEQUENCE;
use crate::rl::space::Space;

/// A value the host hands a call or reads back from one.
#[derive(Clone, Debug, PartialEq)]
pub enum Owned {
    None,
    Bool(bool),
    Int(i32),
    Float(f64),
    Str(String),
    List(Vec<Owned>),
    Tuple(Vec<Owned>),
    Dict(Vec<(Owned, Owned)>),
    Array(Vec<f64>),
    Random,
    Space(Space),
}

impl Owned {
    /// Copies `v` out; `Err` names the type that cannot be kept or says the value is too big.
    pub fn from_value(v: Value) -> Result<Owned, String> {
        let mut budget = MAX_SEQUENCE;
        Self::copy(v, &mut budget, 0)
    }

    fn copy(v: Value, budget: &mut usize, depth: usize) -> Result<Owned, String> {
        if depth > 32 {
            return Err("estruturas aninhadas demais".into());
        }
        *budget = budget
            .checked_sub(1)
            .ok_or_else(|| format!("mais de {MAX_SEQUENCE} valores num só resultado"))?;
        // In the order a step's results are most often of: floats, flags, the tuple, the array.
        if let Some(f) = v.downcast_ref::<StarlarkFloat>() {
            return Ok(Owned::Float(f.0));
        }
        if let Some(b) = v.unpack_bool() {
            return Ok(Owned::Bool(b));
        }
        if v.is_none() {
            return Ok(Owned::None);
        }
        if let Some(i) = v.unpack_i32() {
            return Ok(Owned::Int(i));
        }
        let mut all = |items: &[Value]| {
            items
                .iter()
                .map(|x| Self::copy(*x, budget, depth + 1))
                .collect::<Result<_, _>>()
        };
        if let Some(t) = TupleRef::from_value(v) {
            return Ok(Owned::Tuple(all(t.content())?));
        }
        if let Some(a) = lang::array_data(v) {
            *budget = budget.saturating_sub(a.len());
            return Ok(Owned::Array(a));
        }
        if let Some(l) = ListRef::from_value(v) {
            return Ok(Owned::List(all(l.content())?));
        }
        if let Some(d) = DictRef::from_value(v) {
            let mut out = Vec::with_capacity(d.len());
            for (k, x) in d.iter() {
                out.push((Self::copy(k, budget, depth + 1)?, Self::copy(x, budget, depth + 1)?));
            }
            return Ok(Owned::Dict(out));
        }
        if let Some(s) = v.unpack_str() {
            return Ok(Owned::Str(s.to_string()));
        }
        if v.downcast_ref::<NpRandom>().is_some() {
            return Ok(Owned::Random);
        }
        if let Some(s) = lang::space_of(v) {
            return Ok(Owned::Space(s));
        }
        // An int beyond 32 bits.
        if let Some(x) = lang::number(v) {
            return Ok(Owned::Float(x));
        }
        Err(format!("um valor do tipo {}", v.get_type()))
    }

    /// An int or a float.
    pub fn as_number(&self) -> Option<f64> {
        match self {
            Owned::Int(i) => Some(*i as f64),
            Owned::Float(x) => Some(*x),
            _ => None,
        }
    }

    /// An array, or a list or tuple of numbers (an array is read in place).
    pub fn as_numbers(&self) -> Option<std::borrow::Cow<'_, [f64]>> {
        match self {
            Owned::Array(a) => Some(std::borrow::Cow::Borrowed(a)),
            Owned::List(xs) | Owned::Tuple(xs) => xs
                .iter()
                .map(Owned::as_number)
                .collect::<Option<Vec<_>>>()
                .map(Into::into),
            _ => None,
        }
    }

    /// Moves the value onto `heap` (an array's numbers are not copied again).
    pub fn into_value(self, heap: Heap<'_>) -> Value<'_> {
        match self {
            Owned::Array(a) => lang::alloc_array(heap, a),
            other => other.to_value(heap),
        }
    }

    pub fn to_value<'v>(&self, heap: Heap<'v>) -> Value<'v> {
        match self {
            Owned::None => Value::new_none(),
            Owned::Bool(b) => Value::new_bool(*b),
            Owned::Int(i) => heap.alloc(*i),
            Owned::Float(x) => heap.alloc(*x),
            Owned::Str(s) => heap.alloc_str(s).to_value(),
            Owned::List(xs) => heap.alloc(AllocList(xs.iter().map(|x| x.to_value(heap)))),
            Owned::Tuple(xs) => heap.alloc(AllocTuple(xs.iter().map(|x| x.to_value(heap)))),
            Owned::Dict(kv) => heap.alloc(AllocDict(kv.iter().map(|(k, x)| (k.to_value(heap), x.to_value(heap))))),
            Owned::Array(a) => lang::alloc_array(heap, a.clone()),
            Owned::Random => heap.alloc(NpRandom),
            Owned::Space(s) => heap.alloc(SpaceValue(s.clone())),
        }
    }
}
