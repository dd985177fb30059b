//! A serde serializer that builds Python objects straight from a gfins output: the same keys,
//! nesting and values as its JSON (`gfins ... --format json`), without the text. A sequence of
//! numbers becomes a float64 numpy array built from one Rust buffer, a non-empty sequence of
//! equally long numeric sequences a 2-D array; a struct or map a `dict` in field order; `None`
//! and unit `None`; enums as serde_json writes them (a unit variant its name, others
//! `{variant: value}`). An empty sequence is an empty `list`, as `json.loads` gives it.
//! Numbers are finite: the outputs are checked ([`gfins::output::export::Report::check_finite`])
//! before they are built.

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};
use pyo3::BoundObject;
use serde::ser::{self, Serialize};

/// What one value serializes to: numbers and numeric sequences stay Rust values until their
/// parent knows whether they form an array.
enum Node {
    Float(f64),
    Int(i128),
    Numbers(Vec<f64>),
    Object(PyObject),
}

impl Node {
    fn number(&self) -> Option<f64> {
        match self {
            Node::Float(v) => Some(*v),
            Node::Int(v) => Some(*v as f64),
            _ => None,
        }
    }

    fn into_py(self, py: Python<'_>) -> PyResult<PyObject> {
        Ok(match self {
            Node::Float(v) => v.into_pyobject(py)?.into_any().unbind(),
            Node::Int(v) => v.into_pyobject(py)?.into_any().unbind(),
            Node::Numbers(v) if v.is_empty() => PyList::empty(py).into_any().unbind(),
            Node::Numbers(v) => PyArray1::from_vec(py, v).into_any().unbind(),
            Node::Object(o) => o,
        })
    }
}

/// The serializer's error: a message (serde's custom errors; a Python error's text).
#[derive(Debug)]
pub struct Error(String);

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Error {}

impl ser::Error for Error {
    fn custom<T: std::fmt::Display>(msg: T) -> Self {
        Error(msg.to_string())
    }
}

impl From<PyErr> for Error {
    fn from(e: PyErr) -> Self {
        Error(e.to_string())
    }
}

thread_local! {
    /// Whether the current [`to_python`] met a number that is not finite (written `None`, as
    /// serde_json writes `null`).
    static NON_FINITE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// `value` as Python objects (see the module docs), and whether a number in it was not finite
/// (then `None` in its place, as serde_json writes `null`; the caller decides whether that is
/// an error, as the CLI's check before writing does).
///
/// # Errors
/// A Python error building them, or a map key that is not a string or number.
pub fn to_python<T: Serialize + ?Sized>(py: Python<'_>, value: &T) -> PyResult<(PyObject, bool)> {
    NON_FINITE.with(|c| c.set(false));
    let obj = value
        .serialize(Serializer { py })
        .and_then(|n| n.into_py(py).map_err(Error::from))
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.0))?;
    Ok((obj, NON_FINITE.with(|c| c.get())))
}

/// Not a finite number (the answer of [`Number`] for anything else).
#[derive(Debug)]
struct NotNumber;

impl std::fmt::Display for NotNumber {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("not a number")
    }
}

impl std::error::Error for NotNumber {}

impl ser::Error for NotNumber {
    fn custom<T: std::fmt::Display>(_msg: T) -> Self {
        NotNumber
    }
}

/// A serializer that answers a finite number and refuses anything else: the fast path of a
/// sequence's items while they are all numbers (the rest is serialized again in full).
struct Number;

macro_rules! number_as {
    ($($method:ident: $t:ty),*) => {
        $(fn $method(self, v: $t) -> Result<f64, NotNumber> {
            Ok(v as f64)
        })*
    };
}

macro_rules! refuse {
    ($($method:ident($($arg:ident: $t:ty),*)),*) => {
        $(fn $method(self, $(_: $t),*) -> Result<f64, NotNumber> {
            Err(NotNumber)
        })*
    };
}

impl ser::Serializer for Number {
    type Ok = f64;
    type Error = NotNumber;
    type SerializeSeq = ser::Impossible<f64, NotNumber>;
    type SerializeTuple = ser::Impossible<f64, NotNumber>;
    type SerializeTupleStruct = ser::Impossible<f64, NotNumber>;
    type SerializeTupleVariant = ser::Impossible<f64, NotNumber>;
    type SerializeMap = ser::Impossible<f64, NotNumber>;
    type SerializeStruct = ser::Impossible<f64, NotNumber>;
    type SerializeStructVariant = ser::Impossible<f64, NotNumber>;

    number_as!(serialize_i8: i8, serialize_i16: i16, serialize_i32: i32, serialize_i64: i64,
               serialize_u8: u8, serialize_u16: u16, serialize_u32: u32, serialize_u64: u64,
               serialize_f32: f32);
    fn serialize_f64(self, v: f64) -> Result<f64, NotNumber> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(NotNumber)
        }
    }
    refuse!(serialize_bool(a: bool), serialize_char(a: char), serialize_str(a: &str),
            serialize_bytes(a: &[u8]), serialize_none(), serialize_unit(),
            serialize_unit_struct(a: &'static str),
            serialize_unit_variant(a: &'static str, b: u32, c: &'static str));
    fn serialize_some<T: Serialize + ?Sized>(self, _: &T) -> Result<f64, NotNumber> {
        Err(NotNumber)
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: &T,
    ) -> Result<f64, NotNumber> {
        Err(NotNumber)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<f64, NotNumber> {
        Err(NotNumber)
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, NotNumber> {
        Err(NotNumber)
    }
    fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, NotNumber> {
        Err(NotNumber)
    }
    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, NotNumber> {
        Err(NotNumber)
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, NotNumber> {
        Err(NotNumber)
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, NotNumber> {
        Err(NotNumber)
    }
    fn serialize_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStruct, NotNumber> {
        Err(NotNumber)
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, NotNumber> {
        Err(NotNumber)
    }
}

#[derive(Clone, Copy)]
struct Serializer<'py> {
    py: Python<'py>,
}

impl<'py> Serializer<'py> {
    fn object<T: IntoPyObject<'py>>(self, v: T) -> Result<Node, Error> {
        Ok(Node::Object(
            v.into_pyobject(self.py)
                .map_err(|e| Error::from(e.into()))?
                .into_any()
                .unbind(),
        ))
    }

    fn tagged(self, variant: &'static str, value: Node) -> Result<Node, Error> {
        let d = PyDict::new(self.py);
        d.set_item(variant, value.into_py(self.py)?)?;
        Ok(Node::Object(d.into_any().unbind()))
    }
}

/// A sequence (or tuple) being built: numbers go straight into one buffer until an item is
/// not a number.
struct Seq<'py> {
    py: Python<'py>,
    numbers: Vec<f64>,
    items: Option<Vec<Node>>,
    variant: Option<&'static str>,
}

impl<'py> Seq<'py> {
    fn push(&mut self, node: Node) {
        match (&mut self.items, node.number()) {
            (None, Some(v)) => self.numbers.push(v),
            (None, None) => {
                let mut items: Vec<Node> = self.numbers.drain(..).map(Node::Float).collect();
                items.push(node);
                self.items = Some(items);
            }
            (Some(items), _) => items.push(node),
        }
    }

    fn finish(self) -> Result<Node, Error> {
        let py = self.py;
        let node = match self.items {
            None => Node::Numbers(self.numbers),
            Some(items) => Self::rows(py, items)?,
        };
        match self.variant {
            Some(v) => Serializer { py }.tagged(v, node),
            None => Ok(node),
        }
    }

    /// Items that are not all numbers: a 2-D array when they are equally long numeric
    /// sequences, else a list.
    fn rows(py: Python<'py>, items: Vec<Node>) -> Result<Node, Error> {
        let Some(Node::Numbers(first)) = items.first() else {
            return list(py, items);
        };
        let n = first.len();
        if !items
            .iter()
            .all(|x| matches!(x, Node::Numbers(v) if v.len() == n))
        {
            return list(py, items);
        }
        let mut flat = Vec::with_capacity(items.len() * n);
        for r in &items {
            if let Node::Numbers(v) = r {
                flat.extend_from_slice(v);
            }
        }
        let a: Bound<'py, PyArray2<f64>> =
            PyArray1::from_vec(py, flat).reshape([items.len(), n])?;
        Ok(Node::Object(a.into_any().unbind()))
    }
}

fn list(py: Python<'_>, items: Vec<Node>) -> Result<Node, Error> {
    let objs = items
        .into_iter()
        .map(|n| n.into_py(py))
        .collect::<PyResult<Vec<_>>>()?;
    Ok(Node::Object(PyList::new(py, objs)?.into_any().unbind()))
}

/// A map or struct being built.
struct Map<'py> {
    py: Python<'py>,
    dict: Bound<'py, PyDict>,
    key: Option<PyObject>,
    variant: Option<&'static str>,
}

impl Map<'_> {
    fn finish(self) -> Result<Node, Error> {
        let node = Node::Object(self.dict.into_any().unbind());
        match self.variant {
            Some(v) => Serializer { py: self.py }.tagged(v, node),
            None => Ok(node),
        }
    }
}

impl<'py> ser::Serializer for Serializer<'py> {
    type Ok = Node;
    type Error = Error;
    type SerializeSeq = Seq<'py>;
    type SerializeTuple = Seq<'py>;
    type SerializeTupleStruct = Seq<'py>;
    type SerializeTupleVariant = Seq<'py>;
    type SerializeMap = Map<'py>;
    type SerializeStruct = Map<'py>;
    type SerializeStructVariant = Map<'py>;

    fn serialize_bool(self, v: bool) -> Result<Node, Error> {
        self.object(v)
    }
    fn serialize_i8(self, v: i8) -> Result<Node, Error> {
        Ok(Node::Int(v.into()))
    }
    fn serialize_i16(self, v: i16) -> Result<Node, Error> {
        Ok(Node::Int(v.into()))
    }
    fn serialize_i32(self, v: i32) -> Result<Node, Error> {
        Ok(Node::Int(v.into()))
    }
    fn serialize_i64(self, v: i64) -> Result<Node, Error> {
        Ok(Node::Int(v.into()))
    }
    fn serialize_u8(self, v: u8) -> Result<Node, Error> {
        Ok(Node::Int(v.into()))
    }
    fn serialize_u16(self, v: u16) -> Result<Node, Error> {
        Ok(Node::Int(v.into()))
    }
    fn serialize_u32(self, v: u32) -> Result<Node, Error> {
        Ok(Node::Int(v.into()))
    }
    fn serialize_u64(self, v: u64) -> Result<Node, Error> {
        Ok(Node::Int(v.into()))
    }
    fn serialize_f32(self, v: f32) -> Result<Node, Error> {
        self.serialize_f64(v.into())
    }
    fn serialize_f64(self, v: f64) -> Result<Node, Error> {
        if v.is_finite() {
            Ok(Node::Float(v))
        } else {
            // serde_json writes a non-finite number as null.
            NON_FINITE.with(|c| c.set(true));
            Ok(Node::Object(self.py.None()))
        }
    }
    fn serialize_char(self, v: char) -> Result<Node, Error> {
        self.object(v.to_string())
    }
    fn serialize_str(self, v: &str) -> Result<Node, Error> {
        self.object(v)
    }
    fn serialize_bytes(self, v: &[u8]) -> Result<Node, Error> {
        Ok(Node::Numbers(v.iter().map(|&b| f64::from(b)).collect()))
    }
    fn serialize_none(self) -> Result<Node, Error> {
        Ok(Node::Object(self.py.None()))
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<Node, Error> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<Node, Error> {
        Ok(Node::Object(self.py.None()))
    }
    fn serialize_unit_struct(self, _name: &'static str) -> Result<Node, Error> {
        self.serialize_unit()
    }
    fn serialize_unit_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
    ) -> Result<Node, Error> {
        self.object(variant)
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _name: &'static str,
        value: &T,
    ) -> Result<Node, Error> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        value: &T,
    ) -> Result<Node, Error> {
        let v = value.serialize(self)?;
        self.tagged(variant, v)
    }
    fn serialize_seq(self, len: Option<usize>) -> Result<Seq<'py>, Error> {
        Ok(Seq {
            py: self.py,
            numbers: Vec::with_capacity(len.unwrap_or(0)),
            items: None,
            variant: None,
        })
    }
    fn serialize_tuple(self, len: usize) -> Result<Seq<'py>, Error> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_struct(self, _name: &'static str, len: usize) -> Result<Seq<'py>, Error> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        len: usize,
    ) -> Result<Seq<'py>, Error> {
        let mut s = self.serialize_seq(Some(len))?;
        s.variant = Some(variant);
        Ok(s)
    }
    fn serialize_map(self, _len: Option<usize>) -> Result<Map<'py>, Error> {
        Ok(Map {
            py: self.py,
            dict: PyDict::new(self.py),
            key: None,
            variant: None,
        })
    }
    fn serialize_struct(self, _name: &'static str, len: usize) -> Result<Map<'py>, Error> {
        self.serialize_map(Some(len))
    }
    fn serialize_struct_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        len: usize,
    ) -> Result<Map<'py>, Error> {
        let mut m = self.serialize_map(Some(len))?;
        m.variant = Some(variant);
        Ok(m)
    }
}

macro_rules! seq_impl {
    ($trait:ident, $method:ident) => {
        impl ser::$trait for Seq<'_> {
            type Ok = Node;
            type Error = Error;
            fn $method<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Error> {
                if self.items.is_none() {
                    if let Ok(v) = value.serialize(Number) {
                        self.numbers.push(v);
                        return Ok(());
                    }
                }
                let node = value.serialize(Serializer { py: self.py })?;
                self.push(node);
                Ok(())
            }
            fn end(self) -> Result<Node, Error> {
                self.finish()
            }
        }
    };
}

seq_impl!(SerializeSeq, serialize_element);
seq_impl!(SerializeTuple, serialize_element);
seq_impl!(SerializeTupleStruct, serialize_field);
seq_impl!(SerializeTupleVariant, serialize_field);

impl ser::SerializeMap for Map<'_> {
    type Ok = Node;
    type Error = Error;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), Error> {
        // serde_json writes a number key as its decimal text; so does this.
        let k = match key.serialize(Serializer { py: self.py })? {
            Node::Float(v) => PyString::new(self.py, &v.to_string()).into_any().unbind(),
            Node::Int(v) => PyString::new(self.py, &v.to_string()).into_any().unbind(),
            Node::Object(o) if o.bind(self.py).is_instance_of::<PyString>() => o,
            _ => return Err(Error("a map key must be a string or a number".into())),
        };
        self.key = Some(k);
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Error> {
        let k = self
            .key
            .take()
            .ok_or_else(|| Error("a map value without a key".into()))?;
        let v = value
            .serialize(Serializer { py: self.py })?
            .into_py(self.py)?;
        self.dict.set_item(k, v)?;
        Ok(())
    }
    fn end(self) -> Result<Node, Error> {
        self.finish()
    }
}

macro_rules! struct_impl {
    ($trait:ident) => {
        impl ser::$trait for Map<'_> {
            type Ok = Node;
            type Error = Error;
            fn serialize_field<T: Serialize + ?Sized>(
                &mut self,
                key: &'static str,
                value: &T,
            ) -> Result<(), Error> {
                let v = value
                    .serialize(Serializer { py: self.py })?
                    .into_py(self.py)?;
                self.dict.set_item(key, v)?;
                Ok(())
            }
            fn end(self) -> Result<Node, Error> {
                self.finish()
            }
        }
    };
}

struct_impl!(SerializeStruct);
struct_impl!(SerializeStructVariant);
