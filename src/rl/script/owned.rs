//! [`Owned`]: a script value copied out of the interpreter, so that an env's `self` outlives the
//! call that made it.
//!
//! Each call of a script runs on a fresh heap that is dropped when the call returns: nothing
//! leaks from step to step, and the same `self` and seed always give the same call. Between
//! calls, `self`'s attributes are held here.

use starlark::values::dict::{AllocDict, DictRef};
use starlark::values::list::{AllocList, ListRef};
use starlark::values::tuple::{AllocTuple, TupleRef};
use starlark::values::{Heap, Value, ValueLike};
use starlark_map::small_map::SmallMap;

use super::lang::{self, EnvSelf, NpRandom, SpaceValue};
use super::MAX_SEQUENCE;
use crate::rl::space::Space;

/// A value that can live in `self` between calls.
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

/// `self`'s attributes, in the order they were first set.
pub type Attrs = Vec<(String, Owned)>;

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
            .ok_or_else(|| format!("mais de {MAX_SEQUENCE} valores guardados em self"))?;
        if v.is_none() {
            return Ok(Owned::None);
        }
        if let Some(b) = v.unpack_bool() {
            return Ok(Owned::Bool(b));
        }
        if let Some(i) = v.unpack_i32() {
            return Ok(Owned::Int(i));
        }
        if let Some(s) = v.unpack_str() {
            return Ok(Owned::Str(s.to_string()));
        }
        if let Some(a) = lang::array_data(v) {
            *budget = budget.saturating_sub(a.len());
            return Ok(Owned::Array(a));
        }
        if let Some(x) = lang::number(v) {
            return Ok(Owned::Float(x));
        }
        if v.downcast_ref::<NpRandom>().is_some() {
            return Ok(Owned::Random);
        }
        if let Some(s) = lang::space_of(v) {
            return Ok(Owned::Space(s));
        }
        let mut all = |items: &[Value]| {
            items
                .iter()
                .map(|x| Self::copy(*x, budget, depth + 1))
                .collect::<Result<_, _>>()
        };
        if let Some(l) = ListRef::from_value(v) {
            return Ok(Owned::List(all(l.content())?));
        }
        if let Some(t) = TupleRef::from_value(v) {
            return Ok(Owned::Tuple(all(t.content())?));
        }
        if let Some(d) = DictRef::from_value(v) {
            let mut out = Vec::with_capacity(d.len());
            for (k, x) in d.iter() {
                out.push((Self::copy(k, budget, depth + 1)?, Self::copy(x, budget, depth + 1)?));
            }
            return Ok(Owned::Dict(out));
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

    /// An array, or a list or tuple of numbers.
    pub fn as_numbers(&self) -> Option<Vec<f64>> {
        match self {
            Owned::Array(a) => Some(a.clone()),
            Owned::List(xs) | Owned::Tuple(xs) => xs.iter().map(Owned::as_number).collect(),
            _ => None,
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

/// A fresh `self` holding `attrs`.
pub fn alloc_self<'v>(heap: Heap<'v>, attrs: &Attrs) -> Value<'v> {
    let mut map = SmallMap::with_capacity(attrs.len());
    for (k, v) in attrs {
        map.insert(k.clone(), v.to_value(heap));
    }
    heap.alloc_complex_no_freeze(EnvSelf(std::cell::RefCell::new(map)))
}

/// `self`'s attributes copied out, or the attribute that cannot be kept and why.
pub fn read_self(v: Value) -> Result<Attrs, (String, String)> {
    let this = v.downcast_ref::<EnvSelf>().expect("self is an EnvSelf");
    let attrs = this.0.borrow();
    attrs
        .iter()
        .map(|(k, x)| {
            Owned::from_value(*x)
                .map(|o| (k.clone(), o))
                .map_err(|e| (k.clone(), e))
        })
        .collect()
}
