//! A small reader of FlatBuffers, the binary layout of `.tflite` files:
//! tables through their vtables, vectors, strings and unions, every offset
//! checked against the buffer (a truncated or foreign file is an error,
//! never a panic or an out-of-bounds read).
//!
//! The layout (flatbuffers.dev, "FlatBuffers internals"): the buffer starts
//! with a `u32` offset to the root table; a table starts with an `i32`
//! that, subtracted from the table's position, gives its vtable; a vtable
//! is `u16` size of the vtable, `u16` size of the table, then one `u16`
//! per field, the field's offset from the table's start (0: absent, the
//! schema's default). An offset field holds a `u32` relative to its own
//! position; a vector is a `u32` count followed by its elements; a vector
//! of tables holds such offsets; a string is a vector of bytes.

/// A reader's error: what was wrong, where.
pub type FbResult<T> = std::result::Result<T, String>;

fn slice(buf: &[u8], pos: usize, len: usize) -> FbResult<&[u8]> {
    pos.checked_add(len)
        .and_then(|end| buf.get(pos..end))
        .ok_or_else(|| format!("truncated or corrupt: {len} bytes at offset {pos}, past the end ({} bytes)", buf.len()))
}

fn read_u16(buf: &[u8], pos: usize) -> FbResult<u16> {
    Ok(u16::from_le_bytes(slice(buf, pos, 2)?.try_into().unwrap()))
}

fn read_u32(buf: &[u8], pos: usize) -> FbResult<u32> {
    Ok(u32::from_le_bytes(slice(buf, pos, 4)?.try_into().unwrap()))
}

/// Follows the `u32` offset stored at `pos`.
fn follow(buf: &[u8], pos: usize) -> FbResult<usize> {
    let off = read_u32(buf, pos)? as usize;
    let at = pos.checked_add(off).ok_or("offset overflows")?;
    if at >= buf.len() {
        return Err(format!("truncated or corrupt: an offset to {at}, past the end ({} bytes)", buf.len()));
    }
    Ok(at)
}

/// A table in a buffer.
#[derive(Clone, Copy)]
pub struct Table<'a> {
    buf: &'a [u8],
    pos: usize,
    vtable: usize,
    vtable_len: usize,
}

impl<'a> Table<'a> {
    /// The root table of a buffer.
    pub fn root(buf: &'a [u8]) -> FbResult<Table<'a>> {
        let pos = follow(buf, 0)?;
        Table::at(buf, pos)
    }

    fn at(buf: &'a [u8], pos: usize) -> FbResult<Table<'a>> {
        let soff = i32::from_le_bytes(slice(buf, pos, 4)?.try_into().unwrap()) as i64;
        let vtable = pos as i64 - soff;
        if vtable < 0 || vtable as usize >= buf.len() {
            return Err(format!("table at {pos}: its vtable lies outside the file"));
        }
        let vtable = vtable as usize;
        let vtable_len = read_u16(buf, vtable)? as usize;
        if vtable_len < 4 || vtable_len % 2 != 0 {
            return Err(format!("table at {pos}: a vtable of {vtable_len} bytes"));
        }
        slice(buf, vtable, vtable_len)?;
        Ok(Table { buf, pos, vtable, vtable_len })
    }

    /// The position of field `id` in the buffer, `None` where absent.
    fn field(&self, id: usize) -> FbResult<Option<usize>> {
        let entry = 4 + 2 * id;
        if entry + 2 > self.vtable_len {
            return Ok(None);
        }
        let off = read_u16(self.buf, self.vtable + entry)? as usize;
        Ok((off != 0).then_some(self.pos + off))
    }

    /// A `u8` (or bool, or enum of a byte) field, `default` where absent.
    pub fn u8(&self, id: usize, default: u8) -> FbResult<u8> {
        match self.field(id)? {
            Some(p) => Ok(slice(self.buf, p, 1)?[0]),
            None => Ok(default),
        }
    }

    /// An `i32` field.
    pub fn i32(&self, id: usize, default: i32) -> FbResult<i32> {
        match self.field(id)? {
            Some(p) => Ok(read_u32(self.buf, p)? as i32),
            None => Ok(default),
        }
    }

    /// A `u32` field.
    pub fn u32(&self, id: usize, default: u32) -> FbResult<u32> {
        match self.field(id)? {
            Some(p) => read_u32(self.buf, p),
            None => Ok(default),
        }
    }

    /// A `u64` field.
    pub fn u64(&self, id: usize, default: u64) -> FbResult<u64> {
        match self.field(id)? {
            Some(p) => Ok(u64::from_le_bytes(slice(self.buf, p, 8)?.try_into().unwrap())),
            None => Ok(default),
        }
    }

    /// A sub-table field (or a union's value).
    pub fn table(&self, id: usize) -> FbResult<Option<Table<'a>>> {
        match self.field(id)? {
            Some(p) => Ok(Some(Table::at(self.buf, follow(self.buf, p)?)?)),
            None => Ok(None),
        }
    }

    /// A vector field.
    pub fn vector(&self, id: usize) -> FbResult<Option<Vector<'a>>> {
        match self.field(id)? {
            Some(p) => {
                let at = follow(self.buf, p)?;
                let len = read_u32(self.buf, at)? as usize;
                Ok(Some(Vector { buf: self.buf, pos: at + 4, len }))
            }
            None => Ok(None),
        }
    }

    /// A string field (`None` where absent).
    pub fn string(&self, id: usize) -> FbResult<Option<String>> {
        match self.vector(id)? {
            Some(v) => Ok(Some(String::from_utf8_lossy(v.bytes()?).into_owned())),
            None => Ok(None),
        }
    }

    /// A vector of `i32` (empty where absent).
    pub fn i32s(&self, id: usize) -> FbResult<Vec<i32>> {
        match self.vector(id)? {
            Some(v) => v.i32s(),
            None => Ok(Vec::new()),
        }
    }

    /// A vector of tables (empty where absent).
    pub fn tables(&self, id: usize) -> FbResult<Vec<Table<'a>>> {
        match self.vector(id)? {
            Some(v) => (0..v.len).map(|i| v.table(i)).collect(),
            None => Ok(Vec::new()),
        }
    }
}

/// A vector in a buffer: `len` elements from `pos`.
#[derive(Clone, Copy)]
pub struct Vector<'a> {
    buf: &'a [u8],
    pos: usize,
    /// The number of elements.
    pub len: usize,
}

impl<'a> Vector<'a> {
    /// Its elements as bytes (a vector of `u8`).
    pub fn bytes(&self) -> FbResult<&'a [u8]> {
        slice(self.buf, self.pos, self.len)
    }

    /// Its elements as `i32`.
    pub fn i32s(&self) -> FbResult<Vec<i32>> {
        let b = slice(self.buf, self.pos, self.len.checked_mul(4).ok_or("vector too long")?)?;
        Ok(b.chunks_exact(4).map(|c| i32::from_le_bytes(c.try_into().unwrap())).collect())
    }

    /// Its elements as `u16`.
    pub fn u16s(&self) -> FbResult<Vec<u16>> {
        let b = slice(self.buf, self.pos, self.len.checked_mul(2).ok_or("vector too long")?)?;
        Ok(b.chunks_exact(2).map(|c| u16::from_le_bytes(c.try_into().unwrap())).collect())
    }

    /// Element `i` of a vector of tables.
    pub fn table(&self, i: usize) -> FbResult<Table<'a>> {
        if i >= self.len {
            return Err(format!("element {i} of a vector of {}", self.len));
        }
        Table::at(self.buf, follow(self.buf, self.pos + 4 * i)?)
    }
}
