//! A pickle *reader* that never executes anything: it turns the opcodes into a tree of
//! [`Value`]s in which a call (`REDUCE`, `NEWOBJ`), a class reference (`GLOBAL`) or a state update
//! (`BUILD`) is just a node naming what Python would have done. No Python code runs, no module is
//! imported, and the caller decides what the names mean.
//!
//! Why not `candle_core::pickle::Stack`: it knows only protocol-2 opcodes (SB3's cloudpickled
//! fields are protocol 5), and its memo clones objects on every `BINGET`, so a few kilobytes of
//! crafted pickle can ask for exponentially much memory. Here memo entries are shared (`Rc`),
//! nesting depth is bounded (so that neither reading nor dropping a tree can overflow the stack),
//! and so is the work spent copying containers.
//!
//! Semantics differ from Python's in one documented way: a memo entry is a snapshot of the object
//! when it was memoised (as in candle); a container mutated afterwards (`APPEND`, `SETITEM`,
//! `BUILD`) is copied on write. Picklers fill a container right after creating it, before anything
//! refers to it again, so for the data SB3 and PyTorch write the trees are the same.

use std::collections::HashMap;
use std::rc::Rc;

/// The deepest nesting accepted (tuples in dicts in calls …). SB3's and PyTorch's pickles nest a
/// handful of levels.
pub const MAX_DEPTH: usize = 64;
/// The most container elements copied on write over one pickle.
const MAX_COPIED: usize = 1 << 20;

/// One object of the pickle, unevaluated.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    None,
    Bool(bool),
    Int(i64),
    Float(f64),
    Str(String),
    Bytes(Vec<u8>),
    Tuple(Vec<Rc<Value>>),
    List(Vec<Rc<Value>>),
    /// Key–value pairs in insertion order (also `collections.OrderedDict()`).
    Dict(Vec<(Rc<Value>, Rc<Value>)>),
    /// A reference to `module.name` (a class or a function), not imported.
    Global {
        module: String,
        name: String,
    },
    /// `callable(*args)`, not called.
    Call {
        callable: Rc<Value>,
        args: Rc<Value>,
    },
    /// `obj.__setstate__(state)`, not applied.
    Build {
        obj: Rc<Value>,
        state: Rc<Value>,
    },
    /// `persistent_load(id)`: how PyTorch points at a tensor's storage.
    PersistentId(Rc<Value>),
}

impl Value {
    pub fn as_str(&self) -> Option<&str> {
        match self {
            Value::Str(s) => Some(s),
            _ => None,
        }
    }

    pub fn as_int(&self) -> Option<i64> {
        match self {
            Value::Int(i) => Some(*i),
            _ => None,
        }
    }

    /// The items of a tuple or a list.
    pub fn as_seq(&self) -> Option<&[Rc<Value>]> {
        match self {
            Value::Tuple(v) | Value::List(v) => Some(v),
            _ => None,
        }
    }

    /// `(module, name)` of a global.
    pub fn as_global(&self) -> Option<(&str, &str)> {
        match self {
            Value::Global { module, name } => Some((module, name)),
            _ => None,
        }
    }

    /// The value of `key` in a dict with string keys.
    pub fn get(&self, key: &str) -> Option<&Value> {
        match self {
            Value::Dict(pairs) => pairs
                .iter()
                .find(|(k, _)| k.as_str() == Some(key))
                .map(|(_, v)| v.as_ref()),
            _ => None,
        }
    }
}

/// Why a pickle could not be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PickleError {
    #[error("o pickle termina no meio (byte {0})")]
    Truncated(usize),
    #[error("opcode de pickle não suportado 0x{op:02x} no byte {at}")]
    UnsupportedOpcode { op: u8, at: usize },
    #[error("pickle malformado no byte {at}: {what}")]
    Malformed { at: usize, what: &'static str },
    #[error("pickle aninhado demais (mais de {MAX_DEPTH} níveis)")]
    TooDeep,
    #[error("pickle trabalhoso demais para ler")]
    TooMuchWork,
}

/// A value on the stack or in the memo, with its nesting depth.
#[derive(Clone)]
struct Item {
    value: Rc<Value>,
    depth: usize,
}

enum Slot {
    Mark,
    Item(Item),
}

struct Machine<'a> {
    data: &'a [u8],
    pos: usize,
    stack: Vec<Slot>,
    memo: HashMap<u32, Item>,
    copied: usize,
}

/// Reads one pickle (up to its `STOP`) into a tree, without executing it.
pub fn parse(data: &[u8]) -> Result<Rc<Value>, PickleError> {
    let mut m = Machine {
        data,
        pos: 0,
        stack: Vec::new(),
        memo: HashMap::new(),
        copied: 0,
    };
    m.run()
}

fn leaf(value: Value) -> Item {
    Item {
        value: Rc::new(value),
        depth: 1,
    }
}

impl<'a> Machine<'a> {
    fn malformed(&self, what: &'static str) -> PickleError {
        PickleError::Malformed { at: self.pos, what }
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], PickleError> {
        let end = self
            .pos
            .checked_add(n)
            .filter(|&e| e <= self.data.len())
            .ok_or(PickleError::Truncated(self.pos))?;
        let bytes = &self.data[self.pos..end];
        self.pos = end;
        Ok(bytes)
    }

    fn u8(&mut self) -> Result<u8, PickleError> {
        Ok(self.take(1)?[0])
    }

    fn uint(&mut self, n: usize) -> Result<u64, PickleError> {
        let b = self.take(n)?;
        Ok(b.iter().rev().fold(0u64, |acc, &x| (acc << 8) | x as u64))
    }

    fn len(&mut self, n: usize) -> Result<usize, PickleError> {
        let len = self.uint(n)?;
        // A length past the end of the input is a truncated pickle, not an allocation to attempt.
        usize::try_from(len)
            .ok()
            .filter(|&l| l <= self.data.len() - self.pos)
            .ok_or(PickleError::Truncated(self.pos))
    }

    fn line(&mut self) -> Result<String, PickleError> {
        let rest = &self.data[self.pos..];
        let end = rest
            .iter()
            .position(|&b| b == b'\n')
            .ok_or(PickleError::Truncated(self.data.len()))?;
        let s = std::str::from_utf8(&rest[..end]).map_err(|_| self.malformed("nome que não é UTF-8"))?;
        self.pos += end + 1;
        Ok(s.to_string())
    }

    fn string(&mut self, n: usize) -> Result<String, PickleError> {
        let len = self.len(n)?;
        let b = self.take(len)?;
        String::from_utf8(b.to_vec()).map_err(|_| self.malformed("texto que não é UTF-8"))
    }

    fn push(&mut self, item: Item) -> Result<(), PickleError> {
        if item.depth > MAX_DEPTH {
            return Err(PickleError::TooDeep);
        }
        self.stack.push(Slot::Item(item));
        Ok(())
    }

    fn pop(&mut self) -> Result<Item, PickleError> {
        match self.stack.pop() {
            Some(Slot::Item(item)) => Ok(item),
            Some(Slot::Mark) => Err(self.malformed("marca onde se esperava um objeto")),
            None => Err(self.malformed("pilha vazia")),
        }
    }

    fn pop_mark(&mut self) -> Result<Vec<Item>, PickleError> {
        let mark = self
            .stack
            .iter()
            .rposition(|s| matches!(s, Slot::Mark))
            .ok_or_else(|| self.malformed("falta a marca"))?;
        let items = self
            .stack
            .split_off(mark + 1)
            .into_iter()
            .map(|s| match s {
                Slot::Item(item) => item,
                Slot::Mark => unreachable!("the last mark is at `mark`"),
            })
            .collect();
        self.stack.pop();
        Ok(items)
    }

    fn top(&mut self) -> Result<&mut Item, PickleError> {
        match self.stack.last_mut() {
            Some(Slot::Item(item)) => Ok(item),
            _ => Err(PickleError::Malformed {
                at: self.pos,
                what: "pilha vazia",
            }),
        }
    }

    fn node(children: &[&Item], value: Value) -> Item {
        Item {
            value: Rc::new(value),
            depth: 1 + children.iter().map(|c| c.depth).max().unwrap_or(0),
        }
    }

    fn tuple(items: Vec<Item>) -> Item {
        let depth = 1 + items.iter().map(|c| c.depth).max().unwrap_or(0);
        Item {
            value: Rc::new(Value::Tuple(items.into_iter().map(|i| i.value).collect())),
            depth,
        }
    }

    /// Appends `items` to the list on top of the stack, or pairs them into the dict there.
    fn extend_top(&mut self, items: Vec<Item>, pairs: bool) -> Result<(), PickleError> {
        let at = self.pos;
        let added_depth = 1 + items.iter().map(|c| c.depth).max().unwrap_or(0);
        let top = self.top()?;
        let shared = Rc::strong_count(&top.value) > 1;
        let value = Rc::make_mut(&mut top.value);
        let copied = match value {
            Value::List(v) if !pairs => {
                let copied = if shared { v.len() } else { 0 };
                v.extend(items.into_iter().map(|i| i.value));
                copied
            }
            Value::Dict(v) if pairs => {
                if !items.len().is_multiple_of(2) {
                    return Err(PickleError::Malformed {
                        at,
                        what: "número ímpar de chaves e valores",
                    });
                }
                let copied = if shared { v.len() } else { 0 };
                let mut it = items.into_iter();
                while let (Some(k), Some(val)) = (it.next(), it.next()) {
                    v.push((k.value, val.value));
                }
                copied
            }
            _ => {
                return Err(PickleError::Malformed {
                    at,
                    what: "APPEND ou SETITEM sobre algo que não é lista nem dicionário",
                })
            }
        };
        top.depth = top.depth.max(added_depth);
        if top.depth > MAX_DEPTH {
            return Err(PickleError::TooDeep);
        }
        self.copied += copied;
        if self.copied > MAX_COPIED {
            return Err(PickleError::TooMuchWork);
        }
        Ok(())
    }

    fn memo_get(&mut self, id: u32) -> Result<(), PickleError> {
        let item = self
            .memo
            .get(&id)
            .cloned()
            .ok_or_else(|| self.malformed("referência a um objeto que não está no memo"))?;
        self.push(item)
    }

    fn memo_put(&mut self, id: u32) -> Result<(), PickleError> {
        let item = self.top()?.clone();
        self.memo.insert(id, item);
        Ok(())
    }

    fn run(&mut self) -> Result<Rc<Value>, PickleError> {
        loop {
            let at = self.pos;
            let op = self.u8()?;
            match op {
                // PROTO n
                0x80 => {
                    self.u8()?;
                }
                // FRAME n: a hint for buffered readers; the opcodes follow inline.
                0x95 => {
                    self.uint(8)?;
                }
                b'.' => {
                    let item = self.pop()?;
                    return Ok(item.value);
                }
                b'(' => self.stack.push(Slot::Mark),
                b'0' => {
                    self.stack.pop().ok_or_else(|| self.malformed("pilha vazia"))?;
                }
                b'1' => {
                    self.pop_mark()?;
                }
                b'2' => {
                    let item = self.top()?.clone();
                    self.push(item)?;
                }
                b'N' => self.push(leaf(Value::None))?,
                0x88 => self.push(leaf(Value::Bool(true)))?,
                0x89 => self.push(leaf(Value::Bool(false)))?,
                b'J' => {
                    let v = self.uint(4)? as u32 as i32;
                    self.push(leaf(Value::Int(v as i64)))?
                }
                b'K' => {
                    let v = self.uint(1)?;
                    self.push(leaf(Value::Int(v as i64)))?
                }
                b'M' => {
                    let v = self.uint(2)?;
                    self.push(leaf(Value::Int(v as i64)))?
                }
                // LONG1 n: a little-endian two's-complement integer of n bytes.
                0x8a => {
                    let n = self.u8()? as usize;
                    if n > 8 {
                        return Err(self.malformed("inteiro grande demais"));
                    }
                    let b = self.take(n)?;
                    let mut v: i64 = 0;
                    for (i, &x) in b.iter().enumerate() {
                        v |= (x as i64) << (8 * i);
                    }
                    if n > 0 && n < 8 && b[n - 1] & 0x80 != 0 {
                        v -= 1i64 << (8 * n);
                    }
                    self.push(leaf(Value::Int(v)))?
                }
                b'G' => {
                    let b = self.take(8)?;
                    let v = f64::from_be_bytes(b.try_into().expect("8 bytes"));
                    self.push(leaf(Value::Float(v)))?
                }
                b'X' => {
                    let s = self.string(4)?;
                    self.push(leaf(Value::Str(s)))?
                }
                0x8c => {
                    let s = self.string(1)?;
                    self.push(leaf(Value::Str(s)))?
                }
                0x8d => {
                    let s = self.string(8)?;
                    self.push(leaf(Value::Str(s)))?
                }
                b'C' | b'B' | 0x8e | 0x96 => {
                    let n = match op {
                        b'C' => 1,
                        b'B' => 4,
                        _ => 8,
                    };
                    let len = self.len(n)?;
                    let b = self.take(len)?.to_vec();
                    self.push(leaf(Value::Bytes(b)))?
                }
                b')' => self.push(leaf(Value::Tuple(Vec::new())))?,
                b't' => {
                    let items = self.pop_mark()?;
                    self.push(Self::tuple(items))?
                }
                0x85..=0x87 => {
                    let n = (op - 0x84) as usize;
                    let mut items = Vec::with_capacity(n);
                    for _ in 0..n {
                        items.push(self.pop()?);
                    }
                    items.reverse();
                    self.push(Self::tuple(items))?
                }
                b']' => self.push(leaf(Value::List(Vec::new())))?,
                b'l' => {
                    let items = self.pop_mark()?;
                    self.push(leaf(Value::List(Vec::new())))?;
                    self.extend_top(items, false)?
                }
                b'a' => {
                    let item = self.pop()?;
                    self.extend_top(vec![item], false)?
                }
                b'e' => {
                    let items = self.pop_mark()?;
                    self.extend_top(items, false)?
                }
                b'}' => self.push(leaf(Value::Dict(Vec::new())))?,
                b'd' => {
                    let items = self.pop_mark()?;
                    self.push(leaf(Value::Dict(Vec::new())))?;
                    self.extend_top(items, true)?
                }
                b's' => {
                    let value = self.pop()?;
                    let key = self.pop()?;
                    self.extend_top(vec![key, value], true)?
                }
                b'u' => {
                    let items = self.pop_mark()?;
                    self.extend_top(items, true)?
                }
                b'c' => {
                    let module = self.line()?;
                    let name = self.line()?;
                    self.push(leaf(Value::Global { module, name }))?
                }
                0x93 => {
                    let name = self.pop()?;
                    let module = self.pop()?;
                    let (Some(module), Some(name)) = (module.value.as_str(), name.value.as_str()) else {
                        return Err(self.malformed("STACK_GLOBAL sem módulo e nome"));
                    };
                    self.push(leaf(Value::Global {
                        module: module.to_string(),
                        name: name.to_string(),
                    }))?
                }
                b'R' | 0x81 => {
                    let args = self.pop()?;
                    let callable = self.pop()?;
                    // `collections.OrderedDict()` is how PyTorch pickles a state dict: make it the
                    // dict its SETITEMS fill.
                    let ordered_dict = callable.value.as_global() == Some(("collections", "OrderedDict"))
                        && args.value.as_seq().is_some_and(|a| a.is_empty());
                    let item = if ordered_dict {
                        leaf(Value::Dict(Vec::new()))
                    } else {
                        Self::node(
                            &[&callable, &args],
                            Value::Call {
                                callable: callable.value.clone(),
                                args: args.value.clone(),
                            },
                        )
                    };
                    self.push(item)?
                }
                b'b' => {
                    let state = self.pop()?;
                    let obj = self.pop()?;
                    let item = Self::node(
                        &[&obj, &state],
                        Value::Build {
                            obj: obj.value.clone(),
                            state: state.value.clone(),
                        },
                    );
                    self.push(item)?
                }
                b'Q' => {
                    let id = self.pop()?;
                    let item = Self::node(&[&id], Value::PersistentId(id.value.clone()));
                    self.push(item)?
                }
                b'q' => {
                    let id = self.uint(1)? as u32;
                    self.memo_put(id)?
                }
                b'r' => {
                    let id = self.uint(4)? as u32;
                    self.memo_put(id)?
                }
                0x94 => {
                    let id = u32::try_from(self.memo.len()).map_err(|_| self.malformed("memo cheio"))?;
                    self.memo_put(id)?
                }
                b'h' => {
                    let id = self.uint(1)? as u32;
                    self.memo_get(id)?
                }
                b'j' => {
                    let id = self.uint(4)? as u32;
                    self.memo_get(id)?
                }
                op => return Err(PickleError::UnsupportedOpcode { op, at }),
            }
        }
    }
}

/// Decodes standard base64 (with or without `=` padding), as SB3 writes its `:serialized:` fields.
pub fn base64_decode(text: &str) -> Option<Vec<u8>> {
    fn sextet(c: u8) -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return None,
        } as u32)
    }
    let bytes: Vec<u8> = text.bytes().filter(|c| !c.is_ascii_whitespace()).collect();
    let body = bytes
        .strip_suffix(b"==")
        .or_else(|| bytes.strip_suffix(b"="))
        .unwrap_or(&bytes);
    if body.len() % 4 == 1 {
        return None;
    }
    let mut out = Vec::with_capacity(body.len() / 4 * 3 + 2);
    for chunk in body.chunks(4) {
        let mut acc = 0u32;
        for (i, &c) in chunk.iter().enumerate() {
            acc |= sextet(c)? << (18 - 6 * i);
        }
        let n = chunk.len() - 1;
        out.extend_from_slice(&acc.to_be_bytes()[1..1 + n]);
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn b64(s: &str) -> Vec<u8> {
        base64_decode(s).unwrap()
    }

    #[test]
    fn base64_round_trips_known_strings() {
        assert_eq!(b64("TWFu"), b"Man");
        assert_eq!(b64("TWE="), b"Ma");
        assert_eq!(b64("TQ=="), b"M");
        assert_eq!(b64("TQ"), b"M");
        assert_eq!(b64(""), b"");
        assert_eq!(base64_decode("T"), None);
        assert_eq!(base64_decode("TW!u"), None);
    }

    #[test]
    fn reads_sb3s_policy_class_without_importing_it() {
        // `cloudpickle.dumps(ActorCriticPolicy)` from an SB3 2.9 save (protocol 5).
        let data =
            b64("gAWVOwAAAAAAAACMIXN0YWJsZV9iYXNlbGluZXMzLmNvbW1vbi5wb2xpY2llc5SMEUFjdG9yQ3JpdGljUG9saWN5lJOULg==");
        let v = parse(&data).unwrap();
        assert_eq!(
            v.as_global(),
            Some(("stable_baselines3.common.policies", "ActorCriticPolicy"))
        );
    }

    #[test]
    fn reads_policy_kwargs_with_a_class_and_a_list() {
        // `dict(activation_fn=nn.ReLU, net_arch=[32, 32])`, as SB3 2.9 saves it.
        let data = b64(
            "gAWVTwAAAAAAAAB9lCiMDWFjdGl2YXRpb25fZm6UjBt0b3JjaC5ubi5tb2R1bGVzLmFjdGl2YXRpb26UjARSZUxVlJOUjAhuZXRfYXJjaJRdlChLIEsgZXUu",
        );
        let v = parse(&data).unwrap();
        assert_eq!(
            v.get("activation_fn").and_then(Value::as_global),
            Some(("torch.nn.modules.activation", "ReLU"))
        );
        let arch: Vec<i64> = v
            .get("net_arch")
            .and_then(Value::as_seq)
            .unwrap()
            .iter()
            .map(|x| x.as_int().unwrap())
            .collect();
        assert_eq!(arch, [32, 32]);
    }

    #[test]
    fn small_integers_floats_and_negative_longs() {
        // PROTO 2, MARK, BININT -2, LONG1 (0xff → -1), LONG1 300, BINFLOAT 0.5, TUPLE, STOP
        let mut p = vec![0x80, 2, b'(', b'J'];
        p.extend_from_slice(&(-2i32).to_le_bytes());
        p.extend_from_slice(&[0x8a, 1, 0xff, 0x8a, 2, 0x2c, 0x01, b'G']);
        p.extend_from_slice(&0.5f64.to_be_bytes());
        p.extend_from_slice(b"t.");
        let v = parse(&p).unwrap();
        assert_eq!(
            *v,
            Value::Tuple(vec![
                Rc::new(Value::Int(-2)),
                Rc::new(Value::Int(-1)),
                Rc::new(Value::Int(300)),
                Rc::new(Value::Float(0.5)),
            ])
        );
    }

    #[test]
    fn a_memo_bomb_costs_nothing() {
        // A list, then 200 times: t = (t, t) through the memo. Cloning on every BINGET (as a naive
        // reader does) would need 2^200 nodes; sharing needs 200, and the depth limit stops it.
        let mut p = vec![0x80, 2, b']', b'q', 0];
        for _ in 0..200 {
            p.extend_from_slice(&[b'h', 0, b'h', 0, 0x86, b'q', 0]);
        }
        p.push(b'.');
        assert_eq!(parse(&p), Err(PickleError::TooDeep));
        // Shallow sharing is fine: 40 levels of doubling.
        let mut p = vec![0x80, 2, b']', b'q', 0];
        for _ in 0..40 {
            p.extend_from_slice(&[b'h', 0, b'h', 0, 0x86, b'q', 0]);
        }
        p.push(b'.');
        assert!(parse(&p).is_ok());
    }

    #[test]
    fn deep_nesting_is_refused_not_overflowed() {
        let mut p = vec![0x80, 2, b')'];
        p.extend(std::iter::repeat_n(0x85, 100_000)); // TUPLE1 around the previous one
        p.push(b'.');
        assert_eq!(parse(&p), Err(PickleError::TooDeep));
    }

    #[test]
    fn truncated_and_unknown_input_are_errors() {
        assert!(matches!(
            parse(&[0x80, 2, b'X', 0xff, 0xff, 0xff, 0x7f]),
            Err(PickleError::Truncated(_))
        ));
        assert!(matches!(parse(&[0x80, 2, b'N']), Err(PickleError::Truncated(_))));
        assert!(matches!(
            parse(b"I42\n."),
            Err(PickleError::UnsupportedOpcode { op: b'I', .. })
        ));
        assert!(parse(b".").is_err());
        assert!(parse(&[b'h', 3, b'.']).is_err());
    }

    #[test]
    fn copy_on_write_is_bounded() {
        // A dict memoised, then alternately SETITEM and BINPUT: every SETITEM copies the dict.
        let mut p = vec![0x80, 2, b'}'];
        for i in 0..3000u32 {
            p.push(b'r');
            p.extend_from_slice(&0u32.to_le_bytes());
            p.push(b'J');
            p.extend_from_slice(&i.to_le_bytes());
            p.extend_from_slice(b"Ns");
        }
        p.push(b'.');
        assert_eq!(parse(&p), Err(PickleError::TooMuchWork));
    }
}
