//! The script language: Starlark plus what the module's envs use, under the names a student
//! knows from NumPy and Gymnasium.
//!
//! - `np`: a 1-D float `ndarray` (`np.array`, `np.zeros`, `np.ones`, `np.concatenate`), indexing
//!   and item assignment, `len`, iteration and unpacking, element-wise `+ - * /` and comparisons
//!   (with scalars broadcast), `-a`; the element-wise functions `cos sin tan arccos arcsin arctan
//!   arctan2 hypot sqrt exp log tanh abs floor ceil sign square power minimum maximum clip
//!   deg2rad rad2deg`; the reductions `sum mean min max any all dot linalg.norm`; the constants
//!   `pi e inf nan` and the dtypes `float32 float64 int32 int64` (accepted, and ignored: arrays
//!   are `float64` inside, observations `float32` at the boundary, as SB3 casts them).
//! - `spaces.Box(low, high, shape=None, dtype=None)` and `spaces.Discrete(n)`.
//! - `self.np_random`: `uniform(low=0.0, high=1.0, size=None)`, `integers(low, high=None,
//!   size=None)` (high exclusive), `normal(loc=0.0, scale=1.0, size=None)`, `random(size=None)`,
//!   drawn from the env's own RNG, re-seeded by `reset(seed)`.
//!
//! Comparisons and `+ - * /` are compiled into calls of the `__lt`, `__add`, … builtins below
//! ([`OPERATORS`]), so that they work element-wise on arrays and so that `+` and `*` can refuse a
//! list or string longer than [`super::MAX_SEQUENCE`] before building it.

use std::cell::RefCell;
use std::collections::VecDeque;
use std::fmt;

use allocative::Allocative;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use starlark::any::ProvidesStaticType;
use starlark::environment::{Globals, GlobalsBuilder, LibraryExtension, Methods, MethodsBuilder};
use starlark::eval::Evaluator;
use starlark::starlark_module;
use starlark::values::float::{StarlarkFloat, UnpackFloat};
use starlark::values::list::{AllocList, ListRef};
use starlark::values::none::NoneType;
use starlark::values::tuple::{AllocTuple, TupleRef};
use starlark::values::{
    starlark_value, AllocFrozenValue, AllocValue, Freeze, FreezeResult, Freezer, FrozenHeap, FrozenValue, Heap,
    NoSerialize, StarlarkPagable, StarlarkPagablePanic, StarlarkValue, Trace, Tracer, UnpackValue, Value, ValueLike,
};
use starlark_map::small_map::SmallMap;
use starlark_map::Hashed;

use super::{MAX_SEQUENCE, PRINT_LINES, PRINT_LINE_CHARS};
use crate::rl::rng::EnvRng;
use crate::rl::space::Space;

/// Binary operators compiled into builtin calls, and the builtin each becomes.
pub const OPERATORS: [(&str, &str); 8] = [
    ("+", "__add"),
    ("-", "__sub"),
    ("*", "__mul"),
    ("/", "__truediv"),
    ("<", "__lt"),
    (">", "__gt"),
    ("<=", "__le"),
    (">=", "__ge"),
];

type SResult<T> = starlark::Result<T>;

fn value_error(msg: impl Into<String>) -> starlark::Error {
    starlark::Error::new_value(anyhow::anyhow!(msg.into()))
}

// ---------------------------------------------------------------------------------------------
// Host state reachable from native functions

/// What a call of a script can reach on the host: the env's RNG and its `print` log.
#[derive(ProvidesStaticType)]
pub struct Host {
    pub rng: RefCell<EnvRng>,
    pub prints: RefCell<VecDeque<String>>,
}

impl Host {
    pub fn new(rng: EnvRng) -> Host {
        Host {
            rng: RefCell::new(rng),
            prints: RefCell::new(VecDeque::new()),
        }
    }

    fn of<'a>(eval: &'a Evaluator<'_, '_, '_>) -> SResult<&'a Host> {
        eval.extra
            .and_then(|e| e.downcast_ref::<Host>())
            .ok_or_else(|| value_error("np_random só pode ser usado dentro de reset() ou step()"))
    }
}

/// Captures `print` into the host's bounded log.
pub struct Printer<'a>(pub &'a Host);

impl starlark::PrintHandler for Printer<'_> {
    fn println(&self, text: &str) -> SResult<()> {
        let mut prints = self.0.prints.borrow_mut();
        for line in text.lines() {
            if prints.len() == PRINT_LINES {
                prints.pop_front();
            }
            prints.push_back(line.chars().take(PRINT_LINE_CHARS).collect());
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------
// ndarray

/// A 1-D `float64` array that can be changed in place (`a[0] += 1`).
#[derive(Debug, ProvidesStaticType, NoSerialize, Allocative)]
pub struct NdArray(#[allocative(skip)] pub RefCell<Vec<f64>>);

/// An array defined at the top level of a script, frozen with the module: shared by every env
/// built from it, so it cannot be changed.
#[derive(Debug, ProvidesStaticType, NoSerialize, Allocative, StarlarkPagable)]
pub struct FrozenNdArray(pub Vec<f64>);

unsafe impl<'v> Trace<'v> for NdArray {
    fn trace(&mut self, _tracer: &Tracer<'v>) {}
}

impl Freeze for NdArray {
    type Frozen = FrozenNdArray;
    fn freeze(self, _freezer: &Freezer) -> FreezeResult<FrozenNdArray> {
        Ok(FrozenNdArray(self.0.into_inner()))
    }
}

pub fn alloc_array<'v>(heap: Heap<'v>, data: Vec<f64>) -> Value<'v> {
    heap.alloc_complex(NdArray(RefCell::new(data)))
}

fn write_array(data: &[f64], f: &mut dyn fmt::Write) -> fmt::Result {
    f.write_str("array([")?;
    for (i, x) in data.iter().enumerate() {
        if i > 0 {
            f.write_str(", ")?;
        }
        if x.fract() == 0.0 && x.is_finite() {
            write!(f, "{x:.1}")?;
        } else {
            write!(f, "{x}")?;
        }
    }
    f.write_str("])")
}

impl fmt::Display for NdArray {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_array(&self.0.borrow(), f)
    }
}

impl fmt::Display for FrozenNdArray {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_array(&self.0, f)
    }
}

/// The elements of an array value (either kind), copied.
pub fn array_data(v: Value) -> Option<Vec<f64>> {
    if let Some(a) = v.downcast_ref::<NdArray>() {
        Some(a.0.borrow().clone())
    } else {
        v.downcast_ref::<FrozenNdArray>().map(|a| a.0.clone())
    }
}

/// A number (int or float) as `f64`.
pub fn number(v: Value) -> Option<f64> {
    if let Some(f) = v.downcast_ref::<StarlarkFloat>() {
        return Some(f.0);
    }
    if v.unpack_bool().is_some() {
        return None;
    }
    UnpackFloat::unpack_value(v).ok().flatten().map(|f| f.0)
}

/// An array, or a list or tuple of numbers, as floats.
pub fn floats(v: Value) -> Option<Vec<f64>> {
    if let Some(a) = array_data(v) {
        return Some(a);
    }
    let items = ListRef::from_value(v)
        .map(|l| l.content().to_vec())
        .or_else(|| TupleRef::from_value(v).map(|t| t.content().to_vec()))?;
    items.into_iter().map(number).collect()
}

fn index_of(index: Value, len: usize) -> SResult<usize> {
    let i = index
        .unpack_i32()
        .ok_or_else(|| value_error(format!("o índice de um array é um inteiro, não {}", index.get_type())))?;
    let j = if i < 0 { i as i64 + len as i64 } else { i as i64 };
    if j < 0 || j >= len as i64 {
        return Err(value_error(format!("índice {i} fora do array de tamanho {len}")));
    }
    Ok(j as usize)
}

fn array_at<'v>(data: &[f64], index: Value<'v>, heap: Heap<'v>) -> SResult<Value<'v>> {
    Ok(heap.alloc(data[index_of(index, data.len())?]))
}

fn array_attr<'v>(data: &[f64], attribute: &str, heap: Heap<'v>) -> Option<Value<'v>> {
    match attribute {
        "shape" => Some(heap.alloc(AllocTuple([data.len() as i32]))),
        "size" => Some(heap.alloc(data.len() as i32)),
        "dtype" => Some(heap.alloc_str("float64").to_value()),
        _ => None,
    }
}

fn array_equals(data: &[f64], other: Value) -> bool {
    array_data(other).is_some_and(|o| o == data)
}

/// What both kinds of array answer the same way, over `self.data()`. The operators here serve
/// augmented assignment (`a += b`); `a + b` goes through [`OPERATORS`].
macro_rules! array_value_methods {
    () => {
        fn length(&self) -> SResult<i32> {
            Ok(self.data().len() as i32)
        }
        fn at(&self, index: Value<'v>, heap: Heap<'v>) -> SResult<Value<'v>> {
            array_at(&self.data(), index, heap)
        }
        fn iterate_collect(&self, heap: Heap<'v>) -> SResult<Vec<Value<'v>>> {
            Ok(self.data().iter().map(|x| heap.alloc(*x)).collect())
        }
        fn get_attr(&self, attribute: &str, heap: Heap<'v>) -> Option<Value<'v>> {
            array_attr(&self.data(), attribute, heap)
        }
        fn equals(&self, other: Value<'v>) -> SResult<bool> {
            Ok(array_equals(&self.data(), other))
        }
        fn to_bool(&self) -> bool {
            !self.data().is_empty()
        }
        fn minus(&self, heap: Heap<'v>) -> SResult<Value<'v>> {
            Ok(alloc_array(heap, self.data().iter().map(|x| -x).collect()))
        }
        fn add(&self, rhs: Value<'v>, heap: Heap<'v>) -> Option<SResult<Value<'v>>> {
            Some(array_op(&self.data(), rhs, heap, |a, b| a + b))
        }
        fn sub(&self, rhs: Value<'v>, heap: Heap<'v>) -> SResult<Value<'v>> {
            array_op(&self.data(), rhs, heap, |a, b| a - b)
        }
        fn mul(&self, rhs: Value<'v>, heap: Heap<'v>) -> Option<SResult<Value<'v>>> {
            Some(array_op(&self.data(), rhs, heap, |a, b| a * b))
        }
        fn div(&self, rhs: Value<'v>, heap: Heap<'v>) -> SResult<Value<'v>> {
            array_op(&self.data(), rhs, heap, |a, b| a / b)
        }
    };
}

/// `op` element-wise between an array's elements and `rhs` (an array or a number).
fn array_op<'v>(data: &[f64], rhs: Value<'v>, heap: Heap<'v>, op: fn(f64, f64) -> f64) -> SResult<Value<'v>> {
    let out = zip_operands(Operand::Slice(data), operand(rhs)?, op)?;
    Ok(alloc_array(heap, out))
}

impl NdArray {
    fn data(&self) -> std::cell::Ref<'_, Vec<f64>> {
        self.0.borrow()
    }
}

impl FrozenNdArray {
    fn data(&self) -> &Vec<f64> {
        &self.0
    }
}

#[starlark_value(type = "ndarray")]
impl<'v> StarlarkValue<'v> for NdArray {
    array_value_methods!();

    fn set_at(&self, index: Value<'v>, new_value: Value<'v>) -> SResult<()> {
        let x = number(new_value)
            .ok_or_else(|| value_error(format!("um array guarda números, não {}", new_value.get_type())))?;
        let mut data = self.0.borrow_mut();
        let i = index_of(index, data.len())?;
        data[i] = x;
        Ok(())
    }
}

#[starlark_value(type = "ndarray")]
impl<'v> StarlarkValue<'v> for FrozenNdArray {
    type Canonical = NdArray;
    array_value_methods!();

    fn set_at(&self, _index: Value<'v>, _new_value: Value<'v>) -> SResult<()> {
        Err(value_error(
            "este array foi definido fora de uma função e é compartilhado: não pode ser alterado; \
             copie-o com np.array(...) dentro de reset() ou __init__()",
        ))
    }
}

/// `op` element-wise over two operands of which at least one is an array, the other an array of
/// the same length or a number.
fn elementwise<'v>(a: Value<'v>, b: Value<'v>, heap: Heap<'v>, op: fn(f64, f64) -> f64) -> SResult<Value<'v>> {
    let out = zip_with(a, b, op)?;
    Ok(alloc_array(heap, out))
}

fn operand<'v>(v: Value<'v>) -> SResult<Operand<'v>> {
    if let Some(a) = v.downcast_ref::<NdArray>() {
        Ok(Operand::Shared(a.0.borrow()))
    } else if let Some(a) = v.downcast_ref::<FrozenNdArray>() {
        Ok(Operand::Slice(&a.0))
    } else if let Some(x) = number(v) {
        Ok(Operand::Scalar(x))
    } else if let Some(a) = floats(v) {
        Ok(Operand::Owned(a))
    } else {
        Err(value_error(format!("operação entre um array e {}", v.get_type())))
    }
}

/// One side of an element-wise operation; an array is read where it is, not copied.
enum Operand<'a> {
    Scalar(f64),
    Shared(std::cell::Ref<'a, Vec<f64>>),
    Slice(&'a [f64]),
    Owned(Vec<f64>),
}

impl Operand<'_> {
    fn array(&self) -> Option<&[f64]> {
        match self {
            Operand::Scalar(_) => None,
            Operand::Shared(a) => Some(a),
            Operand::Slice(a) => Some(a),
            Operand::Owned(a) => Some(a),
        }
    }
}

fn zip_with(a: Value, b: Value, op: impl Fn(f64, f64) -> f64) -> SResult<Vec<f64>> {
    zip_operands(operand(a)?, operand(b)?, op)
}

fn zip_operands(a: Operand, b: Operand, op: impl Fn(f64, f64) -> f64) -> SResult<Vec<f64>> {
    Ok(match (a.array(), b.array(), &a, &b) {
        (Some(x), Some(y), _, _) => {
            if x.len() != y.len() {
                return Err(value_error(format!(
                    "arrays de tamanhos diferentes: {} e {}",
                    x.len(),
                    y.len()
                )));
            }
            x.iter().zip(y).map(|(p, q)| op(*p, *q)).collect()
        }
        (Some(x), None, _, Operand::Scalar(s)) => x.iter().map(|p| op(*p, *s)).collect(),
        (None, Some(y), Operand::Scalar(s), _) => y.iter().map(|q| op(*s, *q)).collect(),
        (_, _, Operand::Scalar(s), Operand::Scalar(t)) => vec![op(*s, *t)],
        _ => unreachable!("an operand is a scalar or an array"),
    })
}

fn is_array(v: Value) -> bool {
    v.downcast_ref::<NdArray>().is_some() || v.downcast_ref::<FrozenNdArray>().is_some()
}

/// A unary function over a number (a float back) or an array (an array back).
fn map1<'v>(x: Value<'v>, heap: Heap<'v>, f: fn(f64) -> f64) -> SResult<Value<'v>> {
    if let Some(v) = number(x) {
        return Ok(heap.alloc(f(v)));
    }
    match floats(x) {
        Some(a) => Ok(alloc_array(heap, a.into_iter().map(f).collect())),
        None => Err(value_error(format!(
            "esperava um número ou um array, recebeu {}",
            x.get_type()
        ))),
    }
}

/// A binary function, broadcast like NumPy's over numbers and arrays.
fn map2<'v>(a: Value<'v>, b: Value<'v>, heap: Heap<'v>, f: fn(f64, f64) -> f64) -> SResult<Value<'v>> {
    if let (Some(x), Some(y)) = (number(a), number(b)) {
        return Ok(heap.alloc(f(x, y)));
    }
    elementwise(a, b, heap, f)
}

fn reduce_input(x: Value) -> SResult<Vec<f64>> {
    if let Some(v) = number(x) {
        return Ok(vec![v]);
    }
    if let Some(items) = ListRef::from_value(x)
        .map(|l| l.content().to_vec())
        .or_else(|| TupleRef::from_value(x).map(|t| t.content().to_vec()))
    {
        // Lists of booleans (from comparisons) count as 0/1, as in NumPy.
        return items
            .into_iter()
            .map(|v| v.unpack_bool().map(|b| b as i32 as f64).or_else(|| number(v)))
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| value_error("a lista tem algo que não é número"));
    }
    array_data(x).ok_or_else(|| value_error(format!("esperava um array, recebeu {}", x.get_type())))
}

fn truthy(x: Value) -> SResult<Vec<bool>> {
    if let Some(b) = x.unpack_bool() {
        return Ok(vec![b]);
    }
    Ok(reduce_input(x)?.into_iter().map(|v| v != 0.0).collect())
}

/// A comparison: booleans element-wise when an array is involved (a list of `True`/`False`),
/// else the language's own.
fn compare<'v>(
    a: Value<'v>,
    b: Value<'v>,
    heap: Heap<'v>,
    test: fn(std::cmp::Ordering) -> bool,
    float_test: fn(f64, f64) -> bool,
) -> SResult<Value<'v>> {
    if let Some((x, y)) = float_pair(a, b) {
        return Ok(Value::new_bool(float_test(x, y)));
    }
    if is_array(a) || is_array(b) {
        let out = zip_with(a, b, |x, y| float_test(x, y) as i32 as f64)?;
        return Ok(heap.alloc(AllocList(out.into_iter().map(|v| v != 0.0))));
    }
    if let (Some(x), Some(y)) = (number(a), number(b)) {
        return Ok(Value::new_bool(float_test(x, y)));
    }
    Ok(Value::new_bool(test(a.compare(b)?)))
}

/// Both operands as floats when one is a float and the other a float or an int: most of a
/// step's arithmetic, answered before the checks for arrays and long sequences.
fn float_pair(a: Value, b: Value) -> Option<(f64, f64)> {
    let float = |v: Value| v.downcast_ref::<StarlarkFloat>().map(|f| f.0);
    match (float(a), float(b)) {
        (Some(x), Some(y)) => Some((x, y)),
        (Some(x), None) => b.unpack_i32().map(|y| (x, y as f64)),
        (None, Some(y)) => a.unpack_i32().map(|x| (x as f64, y)),
        (None, None) => None,
    }
}

fn sequence_len(v: Value) -> Option<usize> {
    if v.unpack_str().is_some() || ListRef::from_value(v).is_some() || TupleRef::from_value(v).is_some() {
        v.length().ok().map(|n| n as usize)
    } else {
        None
    }
}

fn too_long(n: u128) -> starlark::Error {
    value_error(format!(
        "isso criaria uma lista ou texto de {n} elementos; o limite é {MAX_SEQUENCE}"
    ))
}

// ---------------------------------------------------------------------------------------------
// self, np_random and spaces

/// The `self` of a whole-env script: attributes kept from call to call.
#[derive(Debug, Trace, ProvidesStaticType, NoSerialize, Allocative)]
pub struct EnvSelf<'v>(#[allocative(skip)] pub RefCell<SmallMap<String, Value<'v>>>);

impl fmt::Display for EnvSelf<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "<env com atributos {}>",
            self.0.borrow().keys().cloned().collect::<Vec<_>>().join(", ")
        )
    }
}

#[starlark_value(type = "env")]
impl<'v> StarlarkValue<'v> for EnvSelf<'v> {
    fn get_attr(&self, attribute: &str, _heap: Heap<'v>) -> Option<Value<'v>> {
        self.0.borrow().get(attribute).copied()
    }
    // `self.x` is read many times a step: the compiled code's hash of `x` spares hashing it again.
    fn get_attr_hashed(&self, attribute: Hashed<&str>, _heap: Heap<'v>) -> Option<Value<'v>> {
        self.0.borrow().get_hashed(attribute).copied()
    }
    fn has_attr(&self, attribute: &str, _heap: Heap<'v>) -> bool {
        self.0.borrow().contains_key(attribute)
    }
    fn dir_attr(&self) -> Vec<String> {
        self.0.borrow().keys().cloned().collect()
    }
    fn set_attr(&self, attribute: &str, new_value: Value<'v>) -> SResult<()> {
        if attribute == "np_random" {
            return Err(value_error(
                "self.np_random é o gerador do ambiente e não pode ser trocado",
            ));
        }
        let mut attrs = self.0.borrow_mut();
        match attrs.get_mut(attribute) {
            Some(slot) => *slot = new_value,
            None => {
                attrs.insert(attribute.to_owned(), new_value);
            }
        }
        Ok(())
    }
}

/// `self.np_random`: the env's seeded generator (its state lives on the host).
#[derive(Debug, ProvidesStaticType, NoSerialize, Allocative, StarlarkPagable)]
pub struct NpRandom;

impl fmt::Display for NpRandom {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Generator(PCG)")
    }
}

impl<'v> AllocValue<'v> for NpRandom {
    fn alloc_value(self, heap: Heap<'v>) -> Value<'v> {
        heap.alloc_simple(self)
    }
}

impl AllocFrozenValue for NpRandom {
    fn alloc_frozen_value(self, heap: &FrozenHeap) -> FrozenValue {
        heap.alloc_simple(self)
    }
}

fn draw<'v>(
    heap: Heap<'v>,
    eval: &Evaluator<'v, '_, '_>,
    size: Option<i32>,
    mut sample: impl FnMut(&mut EnvRng) -> SResult<f64>,
) -> SResult<Value<'v>> {
    let host = Host::of(eval)?;
    let mut rng = host.rng.borrow_mut();
    match size {
        None => Ok(heap.alloc(sample(&mut rng)?)),
        Some(n) if n >= 0 && (n as usize) <= MAX_SEQUENCE => {
            let v = (0..n).map(|_| sample(&mut rng)).collect::<SResult<Vec<_>>>()?;
            Ok(alloc_array(heap, v))
        }
        Some(n) => Err(value_error(format!("size = {n} não é um tamanho válido"))),
    }
}

fn size_arg(size: Value) -> SResult<Option<i32>> {
    if size.is_none() {
        return Ok(None);
    }
    if let Some(n) = size.unpack_i32() {
        return Ok(Some(n));
    }
    match TupleRef::from_value(size).map(|t| t.content().to_vec()).as_deref() {
        Some([n]) if n.unpack_i32().is_some() => Ok(n.unpack_i32()),
        _ => Err(value_error("size precisa ser um inteiro (arrays de uma dimensão)")),
    }
}

#[starlark_module]
fn np_random_methods(builder: &mut MethodsBuilder) {
    fn uniform<'v>(
        #[starlark(this)] _this: Value<'v>,
        low: Option<UnpackFloat>,
        high: Option<UnpackFloat>,
        #[starlark(default = NoneType)] size: Value<'v>,
        eval: &mut Evaluator<'v, '_, '_>,
    ) -> starlark::Result<Value<'v>> {
        let heap = eval.heap();
        let (lo, hi) = (low.map_or(0.0, |x| x.0), high.map_or(1.0, |x| x.0));
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(value_error(format!(
                "uniform({lo}, {hi}): precisa de low <= high, finitos"
            )));
        }
        draw(heap, eval, size_arg(size)?, |rng| {
            Ok(if lo == hi { lo } else { rng.random_range(lo..hi) })
        })
    }

    fn integers<'v>(
        #[starlark(this)] _this: Value<'v>,
        low: i32,
        #[starlark(default = NoneType)] high: Value<'v>,
        #[starlark(default = NoneType)] size: Value<'v>,
        eval: &mut Evaluator<'v, '_, '_>,
    ) -> starlark::Result<Value<'v>> {
        let heap = eval.heap();
        let (lo, hi) = match high.unpack_i32() {
            Some(h) => (low, h),
            None if high.is_none() => (0, low),
            None => return Err(value_error("high precisa ser um inteiro")),
        };
        if lo >= hi {
            return Err(value_error(format!("integers({lo}, {hi}): precisa de low < high")));
        }
        let host = Host::of(eval)?;
        let mut rng = host.rng.borrow_mut();
        match size_arg(size)? {
            None => Ok(heap.alloc(rng.random_range(lo..hi))),
            Some(n) if n >= 0 && (n as usize) <= MAX_SEQUENCE => Ok(heap.alloc(AllocList(
                (0..n).map(|_| rng.random_range(lo..hi)).collect::<Vec<i32>>(),
            ))),
            Some(n) => Err(value_error(format!("size = {n} não é um tamanho válido"))),
        }
    }

    fn normal<'v>(
        #[starlark(this)] _this: Value<'v>,
        loc: Option<UnpackFloat>,
        scale: Option<UnpackFloat>,
        #[starlark(default = NoneType)] size: Value<'v>,
        eval: &mut Evaluator<'v, '_, '_>,
    ) -> starlark::Result<Value<'v>> {
        let heap = eval.heap();
        let (mu, sigma) = (loc.map_or(0.0, |x| x.0), scale.map_or(1.0, |x| x.0));
        if !(mu.is_finite() && sigma.is_finite() && sigma >= 0.0) {
            return Err(value_error("normal(loc, scale): precisa de scale >= 0, finitos"));
        }
        draw(heap, eval, size_arg(size)?, |rng| {
            let z: f64 = StandardNormal.sample(rng);
            Ok(mu + sigma * z)
        })
    }

    fn random<'v>(
        #[starlark(this)] _this: Value<'v>,
        #[starlark(default = NoneType)] size: Value<'v>,
        eval: &mut Evaluator<'v, '_, '_>,
    ) -> starlark::Result<Value<'v>> {
        let heap = eval.heap();
        draw(heap, eval, size_arg(size)?, |rng| Ok(rng.random::<f64>()))
    }
}

starlark::methods_static!(NP_RANDOM_METHODS = np_random_methods);

#[starlark_value(type = "Generator")]
impl<'v> StarlarkValue<'v> for NpRandom {
    fn get_methods() -> Option<&'static Methods> {
        Some(NP_RANDOM_METHODS.methods())
    }
}

/// A Gymnasium space made by `spaces.Box` or `spaces.Discrete`.
#[derive(Debug, Clone, ProvidesStaticType, NoSerialize, Allocative, StarlarkPagablePanic)]
pub struct SpaceValue(#[allocative(skip)] pub Space);

impl fmt::Display for SpaceValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.0 {
            Space::Discrete { n } => write!(f, "Discrete({n})"),
            Space::Box { shape, .. } => write!(f, "Box(shape={shape:?})"),
        }
    }
}

impl<'v> AllocValue<'v> for SpaceValue {
    fn alloc_value(self, heap: Heap<'v>) -> Value<'v> {
        heap.alloc_simple(self)
    }
}

impl AllocFrozenValue for SpaceValue {
    fn alloc_frozen_value(self, heap: &FrozenHeap) -> FrozenValue {
        heap.alloc_simple(self)
    }
}

#[starlark_value(type = "Space")]
impl<'v> StarlarkValue<'v> for SpaceValue {
    fn get_attr(&self, attribute: &str, heap: Heap<'v>) -> Option<Value<'v>> {
        match (&self.0, attribute) {
            (Space::Discrete { n }, "n") => Some(heap.alloc(*n as i32)),
            (Space::Discrete { .. }, "shape") => Some(heap.alloc(AllocTuple::<[i32; 0]>([]))),
            (Space::Box { shape, .. }, "shape") => {
                Some(heap.alloc(AllocTuple(shape.iter().map(|s| *s as i32).collect::<Vec<_>>())))
            }
            (Space::Box { low, .. }, "low") => Some(alloc_array(heap, low.iter().map(|x| *x as f64).collect())),
            (Space::Box { high, .. }, "high") => Some(alloc_array(heap, high.iter().map(|x| *x as f64).collect())),
            _ => None,
        }
    }
}

/// The space a script value stands for.
pub fn space_of(v: Value) -> Option<Space> {
    v.downcast_ref::<SpaceValue>().map(|s| s.0.clone())
}

fn bound(v: Value, len: Option<usize>, what: &str) -> SResult<Vec<f32>> {
    let to_f32 = |x: f64| x as f32;
    if let Some(x) = number(v) {
        let n = len.ok_or_else(|| value_error(format!("com {what} escalar, passe shape=(n,)")))?;
        return Ok(vec![to_f32(x); n]);
    }
    let xs = floats(v).ok_or_else(|| value_error(format!("{what} precisa ser um número ou um array")))?;
    Ok(xs.into_iter().map(to_f32).collect())
}

#[starlark_module]
fn spaces_module(builder: &mut GlobalsBuilder) {
    fn Box<'v>(
        low: Value<'v>,
        high: Value<'v>,
        #[starlark(default = NoneType)] shape: Value<'v>,
        #[starlark(default = NoneType)] dtype: Value<'v>,
    ) -> starlark::Result<SpaceValue> {
        let _ = dtype;
        let len = size_arg(shape)?.map(|n| n.max(0) as usize);
        let low = bound(low, len, "low")?;
        let high = bound(high, len.or(Some(low.len())), "high")?;
        if low.len() != high.len() {
            return Err(value_error(format!(
                "low tem {} valores e high tem {}",
                low.len(),
                high.len()
            )));
        }
        if let Some(n) = len {
            if n != low.len() {
                return Err(value_error(format!("shape=({n},) mas low tem {} valores", low.len())));
            }
        }
        Ok(SpaceValue(Space::vector_box(low, high)))
    }

    fn Discrete(n: i32) -> starlark::Result<SpaceValue> {
        if n < 1 {
            return Err(value_error("Discrete(n) precisa de n >= 1"));
        }
        Ok(SpaceValue(Space::Discrete { n: n as usize }))
    }
}

// ---------------------------------------------------------------------------------------------
// np

#[starlark_module]
fn np_linalg(builder: &mut GlobalsBuilder) {
    fn norm<'v>(x: Value<'v>) -> starlark::Result<f64> {
        Ok(reduce_input(x)?.iter().map(|v| v * v).sum::<f64>().sqrt())
    }
}

#[starlark_module]
fn np_module(builder: &mut GlobalsBuilder) {
    const pi: f64 = std::f64::consts::PI;
    const e: f64 = std::f64::consts::E;
    const inf: f64 = f64::INFINITY;
    const nan: f64 = f64::NAN;
    const float32: &str = "float32";
    const float64: &str = "float64";
    const int32: &str = "int32";
    const int64: &str = "int64";

    fn array<'v>(
        object: Value<'v>,
        #[starlark(default = NoneType)] dtype: Value<'v>,
        heap: Heap<'v>,
    ) -> starlark::Result<Value<'v>> {
        let _ = dtype;
        if let Some(x) = number(object) {
            return Ok(alloc_array(heap, vec![x]));
        }
        let data = floats(object)
            .ok_or_else(|| value_error("np.array aceita uma lista de números (arrays de uma dimensão)"))?;
        Ok(alloc_array(heap, data))
    }

    fn zeros<'v>(
        shape: Value<'v>,
        #[starlark(default = NoneType)] dtype: Value<'v>,
        heap: Heap<'v>,
    ) -> starlark::Result<Value<'v>> {
        let _ = dtype;
        filled(shape, 0.0, heap)
    }

    fn ones<'v>(
        shape: Value<'v>,
        #[starlark(default = NoneType)] dtype: Value<'v>,
        heap: Heap<'v>,
    ) -> starlark::Result<Value<'v>> {
        let _ = dtype;
        filled(shape, 1.0, heap)
    }

    fn concatenate<'v>(arrays: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        let mut out = Vec::new();
        for part in arrays.iterate(heap)? {
            let xs = reduce_input(part)?;
            if out.len() + xs.len() > MAX_SEQUENCE {
                return Err(too_long((out.len() + xs.len()) as u128));
            }
            out.extend(xs);
        }
        Ok(alloc_array(heap, out))
    }

    fn cos<'v>(x: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        map1(x, heap, f64::cos)
    }
    fn sin<'v>(x: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        map1(x, heap, f64::sin)
    }
    fn tan<'v>(x: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        map1(x, heap, f64::tan)
    }
    fn arccos<'v>(x: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        map1(x, heap, f64::acos)
    }
    fn arcsin<'v>(x: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        map1(x, heap, f64::asin)
    }
    fn arctan<'v>(x: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        map1(x, heap, f64::atan)
    }
    fn sqrt<'v>(x: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        map1(x, heap, f64::sqrt)
    }
    fn exp<'v>(x: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        map1(x, heap, f64::exp)
    }
    fn log<'v>(x: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        map1(x, heap, f64::ln)
    }
    fn tanh<'v>(x: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        map1(x, heap, f64::tanh)
    }
    fn abs<'v>(x: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        map1(x, heap, f64::abs)
    }
    fn floor<'v>(x: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        map1(x, heap, f64::floor)
    }
    fn ceil<'v>(x: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        map1(x, heap, f64::ceil)
    }
    fn sign<'v>(x: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        map1(x, heap, |v| if v == 0.0 || v.is_nan() { v } else { v.signum() })
    }
    fn square<'v>(x: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        map1(x, heap, |v| v * v)
    }
    fn deg2rad<'v>(x: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        map1(x, heap, f64::to_radians)
    }
    fn rad2deg<'v>(x: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        map1(x, heap, f64::to_degrees)
    }
    fn arctan2<'v>(y: Value<'v>, x: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        map2(y, x, heap, f64::atan2)
    }
    fn hypot<'v>(a: Value<'v>, b: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        map2(a, b, heap, f64::hypot)
    }
    fn power<'v>(a: Value<'v>, b: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        map2(a, b, heap, f64::powf)
    }
    fn minimum<'v>(a: Value<'v>, b: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        map2(a, b, heap, f64::min)
    }
    fn maximum<'v>(a: Value<'v>, b: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        map2(a, b, heap, f64::max)
    }
    fn clip<'v>(x: Value<'v>, a_min: Value<'v>, a_max: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        let lo = map2(x, a_min, heap, f64::max)?;
        map2(lo, a_max, heap, f64::min)
    }

    fn sum<'v>(x: Value<'v>) -> starlark::Result<f64> {
        Ok(reduce_input(x)?.iter().sum())
    }
    fn mean<'v>(x: Value<'v>) -> starlark::Result<f64> {
        let xs = reduce_input(x)?;
        Ok(xs.iter().sum::<f64>() / xs.len() as f64)
    }
    fn min<'v>(x: Value<'v>) -> starlark::Result<f64> {
        let xs = reduce_input(x)?;
        xs.iter()
            .copied()
            .reduce(f64::min)
            .ok_or_else(|| value_error("np.min de um array vazio"))
    }
    fn max<'v>(x: Value<'v>) -> starlark::Result<f64> {
        let xs = reduce_input(x)?;
        xs.iter()
            .copied()
            .reduce(f64::max)
            .ok_or_else(|| value_error("np.max de um array vazio"))
    }
    fn any<'v>(x: Value<'v>) -> starlark::Result<bool> {
        Ok(truthy(x)?.into_iter().any(|b| b))
    }
    fn all<'v>(x: Value<'v>) -> starlark::Result<bool> {
        Ok(truthy(x)?.into_iter().all(|b| b))
    }
    fn dot<'v>(a: Value<'v>, b: Value<'v>) -> starlark::Result<f64> {
        Ok(zip_with(a, b, |x, y| x * y)?.iter().sum())
    }

    fn isfinite<'v>(x: Value<'v>) -> starlark::Result<bool> {
        Ok(reduce_input(x)?.iter().all(|v| v.is_finite()))
    }
}

fn filled<'v>(shape: Value<'v>, value: f64, heap: Heap<'v>) -> SResult<Value<'v>> {
    match size_arg(shape)? {
        Some(n) if n >= 0 && (n as usize) <= MAX_SEQUENCE => Ok(alloc_array(heap, vec![value; n as usize])),
        Some(n) => Err(too_long(n.max(0) as u128)),
        None => Err(value_error("passe o tamanho, por exemplo np.zeros(3)")),
    }
}

// ---------------------------------------------------------------------------------------------
// Operators, range and the globals

#[starlark_module]
fn operators(builder: &mut GlobalsBuilder) {
    fn __add<'v>(a: Value<'v>, b: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        if let Some((x, y)) = float_pair(a, b) {
            return Ok(heap.alloc(x + y));
        }
        if is_array(a) || is_array(b) {
            return elementwise(a, b, heap, |x, y| x + y);
        }
        if let (Some(n), Some(m)) = (sequence_len(a), sequence_len(b)) {
            if n + m > MAX_SEQUENCE {
                return Err(too_long((n + m) as u128));
            }
        }
        a.add(b, heap)
    }
    fn __sub<'v>(a: Value<'v>, b: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        if let Some((x, y)) = float_pair(a, b) {
            return Ok(heap.alloc(x - y));
        }
        if is_array(a) || is_array(b) {
            return elementwise(a, b, heap, |x, y| x - y);
        }
        a.sub(b, heap)
    }
    fn __mul<'v>(a: Value<'v>, b: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        if let Some((x, y)) = float_pair(a, b) {
            return Ok(heap.alloc(x * y));
        }
        if is_array(a) || is_array(b) {
            return elementwise(a, b, heap, |x, y| x * y);
        }
        let repeat = |seq: Value<'v>, times: Value<'v>| match (sequence_len(seq), times.unpack_i32()) {
            (Some(n), Some(k)) if k > 0 && n as u128 * k as u128 > MAX_SEQUENCE as u128 => {
                Some(too_long(n as u128 * k as u128))
            }
            _ => None,
        };
        if let Some(e) = repeat(a, b).or_else(|| repeat(b, a)) {
            return Err(e);
        }
        a.mul(b, heap)
    }
    fn __truediv<'v>(a: Value<'v>, b: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        // A zero divisor goes on to Starlark's own error.
        if let Some((x, y)) = float_pair(a, b).filter(|(_, y)| *y != 0.0) {
            return Ok(heap.alloc(x / y));
        }
        if is_array(a) || is_array(b) {
            return elementwise(a, b, heap, |x, y| x / y);
        }
        a.div(b, heap)
    }
    fn __lt<'v>(a: Value<'v>, b: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        compare(a, b, heap, |o| o.is_lt(), |x, y| x < y)
    }
    fn __gt<'v>(a: Value<'v>, b: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        compare(a, b, heap, |o| o.is_gt(), |x, y| x > y)
    }
    fn __le<'v>(a: Value<'v>, b: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        compare(a, b, heap, |o| o.is_le(), |x, y| x <= y)
    }
    fn __ge<'v>(a: Value<'v>, b: Value<'v>, heap: Heap<'v>) -> starlark::Result<Value<'v>> {
        compare(a, b, heap, |o| o.is_ge(), |x, y| x >= y)
    }

    /// `range` as a list, refused beyond `MAX_SEQUENCE` elements so that `list(range(n))` cannot
    /// build a giant list in one call.
    fn range<'v>(
        #[starlark(require = pos)] a1: i32,
        #[starlark(require = pos)] a2: Option<i32>,
        #[starlark(require = pos, default = 1)] step: i32,
        heap: Heap<'v>,
    ) -> starlark::Result<Value<'v>> {
        let (start, stop) = match a2 {
            Some(stop) => (a1 as i64, stop as i64),
            None => (0, a1 as i64),
        };
        if step == 0 {
            return Err(value_error("range() com passo 0"));
        }
        let step = step as i64;
        let n = ((stop - start + step - step.signum()) / step).max(0) as u128;
        if n > MAX_SEQUENCE as u128 {
            return Err(too_long(n));
        }
        Ok(heap.alloc(AllocList((0..n as i64).map(|k| (start + k * step) as i32))))
    }
}

/// Every name a script sees.
pub fn globals() -> Globals {
    GlobalsBuilder::extended_by(&[
        LibraryExtension::Print,
        LibraryExtension::StructType,
        LibraryExtension::Map,
        LibraryExtension::Filter,
    ])
    .with(operators)
    .with_namespace("np", |np| {
        np_module(np);
        np.namespace("linalg", np_linalg);
    })
    .with_namespace("spaces", spaces_module)
    .build()
}
