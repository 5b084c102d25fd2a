//! Typed row inputs and outputs of the row driver.
//!
//! Inputs ([`RowInput`]): [`Fixed`] `(N, K)` f64 rows with `K` known at compile time (a
//! kernel gets `&[f64; K]`), [`Flat`] rows of a run-time width, [`Index`] (the row number
//! only, e.g. Monte Carlo samples keyed by index) and tuples of these (all of the same
//! length; a kernel gets a tuple of rows).
//!
//! Outputs ([`RowSet`]): a [`Col`] is one caller-provided buffer of `N` rows of `width`
//! values of an element type ([`Elem`]: f64, u8, bool, u32, i64). A result type is a struct
//! of columns declared once with [`row_outputs!`](crate::row_outputs), which also gives its
//! field list ([`Field`]: name, dtype, per-row shape) so the Python binding can allocate the
//! numpy arrays first and the kernels write straight into them, and an owned variant
//! (`Vec`s) for the Rust API.

use crate::error::{Error, Result};
use std::ops::{Deref, DerefMut};

/// Element types of outputs (the numpy dtype of the array each becomes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Dtype {
    F64,
    U8,
    Bool,
    U32,
    I64,
}

impl Dtype {
    /// Bytes per element.
    pub fn size(self) -> usize {
        match self {
            Dtype::F64 | Dtype::I64 => 8,
            Dtype::U32 => 4,
            Dtype::U8 | Dtype::Bool => 1,
        }
    }
}

/// An output element type.
pub trait Elem: Copy + Send + Sync + 'static {
    /// Its dtype.
    const DTYPE: Dtype;
    /// The value left in rows that were not evaluated (an interrupted call): NaN for
    /// floats, 0 / false otherwise (the row status, `NOT_EVALUATED`, is what tells).
    const UNSET: Self;
    /// Zero (what fresh buffers hold, as numpy's `zeros`).
    const ZERO: Self;
}

impl Elem for f64 {
    const DTYPE: Dtype = Dtype::F64;
    const ZERO: f64 = 0.0;
    const UNSET: f64 = f64::NAN;
}
impl Elem for u8 {
    const DTYPE: Dtype = Dtype::U8;
    const ZERO: u8 = 0;
    const UNSET: u8 = 0;
}
impl Elem for bool {
    const DTYPE: Dtype = Dtype::Bool;
    const ZERO: bool = false;
    const UNSET: bool = false;
}
impl Elem for u32 {
    const DTYPE: Dtype = Dtype::U32;
    const ZERO: u32 = 0;
    const UNSET: u32 = 0;
}
impl Elem for i64 {
    const DTYPE: Dtype = Dtype::I64;
    const ZERO: i64 = 0;
    const UNSET: i64 = -1;
}

/// One field of a result type: its name (the Python dict key / the order of a returned
/// tuple), dtype and per-row shape (the array is `(N, *shape)`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Field {
    pub name: &'static str,
    pub dtype: Dtype,
    pub shape: Vec<usize>,
}

impl Field {
    /// A field description.
    pub fn new(name: &'static str, dtype: Dtype, shape: Vec<usize>) -> Self {
        Field { name, dtype, shape }
    }
    /// Values per row (`None` on overflow).
    pub fn width(&self) -> Option<usize> {
        self.shape.iter().try_fold(1usize, |a, &d| a.checked_mul(d))
    }
    /// Bytes for `n` rows (exact, no overflow for any realistic shape).
    pub fn bytes(&self, n: usize) -> u128 {
        self.shape.iter().fold(n as u128 * self.dtype.size() as u128, |a, &d| a.saturating_mul(d as u128))
    }
}

/// Total bytes of a result of `n` rows with the given fields, plus its (N,) status.
pub fn layout_bytes(fields: &[Field], n: usize) -> u128 {
    fields.iter().fold(n as u128, |a, f| a.saturating_add(f.bytes(n)))
}

// ---------------------------------------------------------------------------------------
// outputs
// ---------------------------------------------------------------------------------------

/// A set of output rows that the driver can split into chunks and single rows. The
/// kernel receives a one-row view of the same type.
pub trait RowSet: Sized + Send {
    /// Every buffer holds exactly `n` rows (an error names the first that does not).
    fn check(&self, n: usize) -> Result<()>;
    /// Split into the first `k` rows and the rest (`k` ≤ the rows held).
    fn split_rows(self, k: usize) -> (Self, Self);
    /// Fill every value with [`Elem::UNSET`] (rows that were not evaluated).
    fn fill_unset(&mut self);
}

/// One output buffer: rows of `width` values of `T`, written in place. Dereferences to
/// its values (for a one-row view: that row).
#[derive(Debug)]
pub struct Col<'a, T> {
    data: &'a mut [T],
    width: usize,
    name: &'static str,
}

impl<'a, T: Elem> Col<'a, T> {
    /// A column named `name` (used in error messages) over `data`.
    pub fn new(name: &'static str, data: &'a mut [T], width: usize) -> Self {
        Col { data, width, name }
    }
    /// Values per row.
    pub fn width(&self) -> usize {
        self.width
    }
    /// The values.
    pub fn values(&mut self) -> &mut [T] {
        self.data
    }
    /// The underlying buffer.
    pub fn into_values(self) -> &'a mut [T] {
        self.data
    }
}

impl<T> Deref for Col<'_, T> {
    type Target = [T];
    #[inline]
    fn deref(&self) -> &[T] {
        self.data
    }
}

impl<T> DerefMut for Col<'_, T> {
    #[inline]
    fn deref_mut(&mut self) -> &mut [T] {
        self.data
    }
}

impl<T: Elem> RowSet for Col<'_, T> {
    fn check(&self, n: usize) -> Result<()> {
        match n.checked_mul(self.width) {
            Some(len) if len == self.data.len() => Ok(()),
            _ => Err(Error::Invalid(format!(
                "internal: output {} has {} values for {} rows of width {}",
                self.name,
                self.data.len(),
                n,
                self.width
            ))),
        }
    }
    #[inline]
    fn split_rows(self, k: usize) -> (Self, Self) {
        let (w, name) = (self.width, self.name);
        let at = k.saturating_mul(w).min(self.data.len());
        let (a, b) = self.data.split_at_mut(at);
        (Col { data: a, width: w, name }, Col { data: b, width: w, name })
    }
    fn fill_unset(&mut self) {
        self.data.fill(T::UNSET);
    }
}

impl RowSet for () {
    fn check(&self, _: usize) -> Result<()> {
        Ok(())
    }
    #[inline]
    fn split_rows(self, _: usize) -> (Self, Self) {
        ((), ())
    }
    fn fill_unset(&mut self) {}
}

/// A run-time list of outputs (the legacy `Vec<Out>` interface); splitting allocates.
impl<R: RowSet> RowSet for Vec<R> {
    fn check(&self, n: usize) -> Result<()> {
        self.iter().try_for_each(|r| r.check(n))
    }
    fn split_rows(self, k: usize) -> (Self, Self) {
        self.into_iter().map(|r| r.split_rows(k)).unzip()
    }
    fn fill_unset(&mut self) {
        self.iter_mut().for_each(|r| r.fill_unset());
    }
}

macro_rules! tuple_rowset {
    ($($t:ident $i:tt),+) => {
        impl<$($t: RowSet),+> RowSet for ($($t,)+) {
            fn check(&self, n: usize) -> Result<()> {
                $(self.$i.check(n)?;)+
                Ok(())
            }
            #[inline]
            #[allow(non_snake_case)]
            fn split_rows(self, k: usize) -> (Self, Self) {
                $(let $t = self.$i.split_rows(k);)+
                (($($t.0,)+), ($($t.1,)+))
            }
            fn fill_unset(&mut self) {
                $(self.$i.fill_unset();)+
            }
        }
    };
}
tuple_rowset!(A 0);
tuple_rowset!(A 0, B 1);
tuple_rowset!(A 0, B 1, C 2);
tuple_rowset!(A 0, B 1, C 2, D 3);

/// A result view that can be built over raw buffers allocated from its field list (the
/// Python binding allocates numpy arrays, then builds the view over them).
pub trait RawView<'a>: RowSet {
    /// Build the view over `ptrs[k]` (field `k` of `fields`, `n` rows each).
    ///
    /// # Safety
    /// Each `ptrs[k]` must point to `n × fields[k].width()` initialised, properly aligned
    /// elements of `fields[k].dtype`, valid and not aliased for `'a`.
    unsafe fn from_raw(n: usize, fields: &[Field], ptrs: &[*mut u8]) -> Result<Self>;
}

/// Helper of [`row_outputs!`](crate::row_outputs): one column over a raw buffer.
///
/// # Safety
/// As [`RawView::from_raw`] for one field.
pub unsafe fn raw_col<'a, T: Elem>(n: usize, field: Option<&Field>, ptr: Option<&*mut u8>) -> Result<Col<'a, T>> {
    let (f, p) = match (field, ptr) {
        (Some(f), Some(p)) => (f, *p),
        _ => return Err(Error::Invalid("internal: field list and buffers differ".into())),
    };
    if f.dtype != T::DTYPE {
        return Err(Error::Invalid(format!("internal: output {} has dtype {:?}, expected {:?}", f.name, f.dtype, T::DTYPE)));
    }
    let w = f.width().ok_or_else(|| Error::Invalid(format!("internal: output {}: shape overflows", f.name)))?;
    let len = n.checked_mul(w).ok_or_else(|| Error::Invalid(format!("internal: output {}: size overflows", f.name)))?;
    let data: &'a mut [T] =
        if len == 0 { &mut [] } else { std::slice::from_raw_parts_mut(p as *mut T, len) };
    Ok(Col::new(f.name, data, w))
}

/// Helper of [`row_outputs!`](crate::row_outputs): one column over an owned vector.
pub fn vec_col<'a, T: Elem>(name: &'static str, v: &'a mut [T], width: usize) -> Col<'a, T> {
    Col::new(name, v, width)
}

/// Helper of [`row_outputs!`](crate::row_outputs): a vector of `n` rows for a field,
/// filled with `fill`, after checking the memory it needs.
pub fn alloc_vec<T: Elem>(what: &str, f: &Field, n: usize, fill: T) -> Result<Vec<T>> {
    super::check_memory(what, f.bytes(n))?;
    let len = f.width().and_then(|w| w.checked_mul(n)).ok_or(Error::Memory {
        what: what.to_string(),
        bytes: f.bytes(n),
        available: None,
    })?;
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| Error::Memory { what: what.to_string(), bytes: f.bytes(n), available: None })?;
    v.resize(len, fill);
    Ok(v)
}

/// Declare a result type of the row driver: ONE field list, from which come
/// - `View<'a>`: a struct of [`Col`]s (the kernel writes `out.field[i] = …` into its
///   one-row view), with [`RowSet`] and [`RawView`];
/// - `View::layout(params…)`: the field list ([`Field`]: name, dtype, per-row shape);
/// - `Owned`: the same fields as `Vec`s plus `status: Vec<u8>`, with
///   `Owned::alloc(n, params…)` (memory checked first) and `owned.view()`.
///
/// ```ignore
/// row_outputs! {
///     /// Outputs of the IK.
///     pub struct IkOut / IkBatch (m: usize) {
///         /// (N, m) lengths.
///         lengths: f64 = [m],
///         /// (N, m, 3) unit vectors.
///         units: f64 = [m, 3],
///     }
/// }
/// ```
/// A field may carry a public (Python) name different from the Rust one:
/// `big_h as "H": f64 = [6]`. Owned buffers start as 0 (f64: `fill`, default 0.0).
#[macro_export]
macro_rules! row_outputs {
    (
        $(#[$meta:meta])*
        $vis:vis struct $view:ident / $owned:ident ( $($p:ident : $pt:ty),* $(,)? ) {
            $( $(#[$fmeta:meta])* $field:ident $(as $pyname:literal)? : $t:ty = [ $($dim:expr),* $(,)? ] ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug)]
        $vis struct $view<'a> {
            $( $(#[$fmeta])* pub $field: $crate::batch::Col<'a, $t>, )+
        }

        impl<'a> $view<'a> {
            /// The field list: names, dtypes and per-row shapes, in declaration order.
            #[allow(unused_variables, clippy::vec_init_then_push)]
            pub fn layout($($p: $pt),*) -> ::std::vec::Vec<$crate::batch::Field> {
                vec![$(
                    $crate::batch::Field::new(
                        $crate::row_outputs!(@name $field $($pyname)?),
                        <$t as $crate::batch::Elem>::DTYPE,
                        vec![$($dim),*],
                    )
                ),+]
            }
        }

        impl<'a> $crate::batch::RowSet for $view<'a> {
            fn check(&self, n: usize) -> $crate::Result<()> {
                $( $crate::batch::RowSet::check(&self.$field, n)?; )+
                Ok(())
            }
            #[inline]
            fn split_rows(self, k: usize) -> (Self, Self) {
                $( let $field = $crate::batch::RowSet::split_rows(self.$field, k); )+
                ($view { $( $field: $field.0, )+ }, $view { $( $field: $field.1, )+ })
            }
            fn fill_unset(&mut self) {
                $( $crate::batch::RowSet::fill_unset(&mut self.$field); )+
            }
        }

        impl<'a> $crate::batch::RawView<'a> for $view<'a> {
            #[allow(unused_assignments)]
            unsafe fn from_raw(n: usize, fields: &[$crate::batch::Field], ptrs: &[*mut u8]) -> $crate::Result<Self> {
                let mut k = 0usize;
                $(
                    let $field = unsafe { $crate::batch::raw_col::<$t>(n, fields.get(k), ptrs.get(k))? };
                    k += 1;
                )+
                Ok($view { $( $field, )+ })
            }
        }

        #[doc = concat!("Owned (`Vec`) storage of [`", stringify!($view), "`] plus the per-row status.")]
        #[derive(Debug, Clone, PartialEq)]
        $vis struct $owned {
            $( $(#[$fmeta])* pub $field: ::std::vec::Vec<$t>, )+
            /// (N,) status codes.
            pub status: ::std::vec::Vec<u8>,
        }

        impl $owned {
            /// Zero-filled buffers for `n` rows (as numpy's `zeros`; kernels write every
            /// value), memory checked first.
            #[allow(unused_assignments)]
            pub fn alloc(n: usize, $($p: $pt),*) -> $crate::Result<Self> {
                let fields = $view::layout($($p),*);
                $crate::batch::check_memory(
                    concat!("the ", stringify!($owned), " outputs"),
                    $crate::batch::layout_bytes(&fields, n),
                )?;
                let mut k = 0usize;
                $(
                    let f = fields.get(k).ok_or_else(|| $crate::Error::Invalid("internal: field list".into()))?;
                    let $field: ::std::vec::Vec<$t> = $crate::batch::alloc_vec(f.name, f, n, <$t as $crate::batch::Elem>::ZERO)?;
                    k += 1;
                )+
                let status = $crate::batch::alloc_vec(
                    "status",
                    &$crate::batch::Field::new("status", $crate::batch::Dtype::U8, vec![]),
                    n,
                    0u8,
                )?;
                Ok($owned { $( $field, )+ status })
            }
            /// The in-place view of these buffers and the status slice.
            pub fn view(&mut self) -> ($view<'_>, &mut [u8]) {
                let n = self.status.len();
                (
                    $view { $(
                        $field: {
                            let len = self.$field.len();
                            $crate::batch::vec_col(
                                $crate::row_outputs!(@name $field $($pyname)?),
                                &mut self.$field,
                                if n == 0 { 0 } else { len / n },
                            )
                        },
                    )+ },
                    &mut self.status,
                )
            }
        }
    };
    (@name $field:ident) => { stringify!($field) };
    (@name $field:ident $py:literal) => { $py };
}

// ---------------------------------------------------------------------------------------
// inputs
// ---------------------------------------------------------------------------------------

/// Rows of input that the driver hands to a kernel, one at a time.
pub trait RowInput: Sync {
    /// What a kernel receives for one row.
    type Row: Copy;
    /// Number of rows.
    fn rows(&self) -> usize;
    /// Row `i` (`i < rows()`).
    fn row(&self, i: usize) -> Self::Row;
    /// The row count, checked: several inputs must agree (an error names the first that
    /// does not). `usize::MAX` means "any" (an absent optional input).
    fn check_rows(&self) -> Result<usize> {
        Ok(self.rows())
    }
}

/// `(N, K)` row-major f64 rows, `K` fixed: a kernel gets `&[f64; K]`.
#[derive(Debug, Clone, Copy)]
pub struct Fixed<'a, const K: usize> {
    rows: &'a [[f64; K]],
}

impl<'a, const K: usize> Fixed<'a, K> {
    /// View a flat slice as `(N, K)` rows; a length not a multiple of `K` is a shape error
    /// naming `name`.
    pub fn new(name: &str, flat: &'a [f64]) -> Result<Self> {
        if K == 0 || flat.len() % K != 0 {
            return Err(Error::shape(name, format!("(N, {K})"), &[flat.len()]));
        }
        // SAFETY: [f64; K] has the size K × 8 and the alignment of f64, so a slice of
        // N·K f64 is exactly a slice of N arrays.
        let rows = unsafe { std::slice::from_raw_parts(flat.as_ptr() as *const [f64; K], flat.len() / K) };
        Ok(Fixed { rows })
    }
    /// The rows.
    pub fn as_rows(&self) -> &'a [[f64; K]] {
        self.rows
    }
}

impl<'a, const K: usize> RowInput for Fixed<'a, K> {
    type Row = &'a [f64; K];
    #[inline]
    fn rows(&self) -> usize {
        self.rows.len()
    }
    #[inline]
    fn row(&self, i: usize) -> &'a [f64; K] {
        &self.rows[i]
    }
}

/// `(N, width)` row-major f64 rows of a run-time width: a kernel gets `&[f64]`.
#[derive(Debug, Clone, Copy)]
pub struct Flat<'a> {
    data: &'a [f64],
    width: usize,
    n: usize,
}

impl<'a> Flat<'a> {
    /// View a flat slice as rows of `width` (a shape error naming `name` otherwise).
    /// Width 0 needs the row count: use [`Flat::with_rows`].
    pub fn new(name: &str, data: &'a [f64], width: usize) -> Result<Self> {
        if width == 0 || data.len() % width != 0 {
            return Err(Error::shape(name, format!("(N, {width})"), &[data.len()]));
        }
        Ok(Flat { data, width, n: data.len() / width })
    }
    /// Exactly `n` rows of `width` (a shape error naming `name` otherwise).
    pub fn with_rows(name: &str, data: &'a [f64], n: usize, width: usize) -> Result<Self> {
        if n.checked_mul(width) != Some(data.len()) {
            return Err(Error::shape(name, format!("({n}, {width})"), &[data.len()]));
        }
        Ok(Flat { data, width, n })
    }
}

impl<'a> RowInput for Flat<'a> {
    type Row = &'a [f64];
    #[inline]
    fn rows(&self) -> usize {
        self.n
    }
    #[inline]
    fn row(&self, i: usize) -> &'a [f64] {
        &self.data[i * self.width..(i + 1) * self.width]
    }
}

/// The row index only (`0..n`): a kernel gets `usize`.
#[derive(Debug, Clone, Copy)]
pub struct Index(pub usize);

impl RowInput for Index {
    type Row = usize;
    #[inline]
    fn rows(&self) -> usize {
        self.0
    }
    #[inline]
    fn row(&self, i: usize) -> usize {
        i
    }
}

/// One row repeated `n` times (a broadcast argument).
#[derive(Debug, Clone, Copy)]
pub struct Repeat<'a, T: Sync> {
    pub value: &'a T,
    pub n: usize,
}

impl<'a, T: Sync> RowInput for Repeat<'a, T> {
    type Row = &'a T;
    #[inline]
    fn rows(&self) -> usize {
        self.n
    }
    #[inline]
    fn row(&self, _: usize) -> &'a T {
        self.value
    }
}

/// An optional input: `None` rows when absent.
impl<I: RowInput> RowInput for Option<I> {
    type Row = Option<I::Row>;
    fn rows(&self) -> usize {
        self.as_ref().map_or(usize::MAX, |i| i.rows())
    }
    #[inline]
    fn row(&self, i: usize) -> Option<I::Row> {
        self.as_ref().map(|x| x.row(i))
    }
}

macro_rules! tuple_input {
    ($($t:ident $i:tt),+) => {
        /// Several inputs of the same length (an absent `Option` input matches any).
        impl<$($t: RowInput),+> RowInput for ($($t,)+) {
            type Row = ($($t::Row,)+);
            fn rows(&self) -> usize {
                let mut n = usize::MAX;
                $( n = n.min(self.$i.rows()); )+
                n
            }
            fn check_rows(&self) -> Result<usize> {
                let n = self.rows();
                let counts = [$(self.$i.check_rows()?),+];
                for (k, &c) in counts.iter().enumerate() {
                    if c != n && c != usize::MAX {
                        return Err(Error::Invalid(format!(
                            "input {} has {} rows, the others {}", k + 1, c, n
                        )));
                    }
                }
                Ok(n)
            }
            #[inline]
            fn row(&self, i: usize) -> Self::Row {
                ($(self.$i.row(i),)+)
            }
        }
    };
}
tuple_input!(A 0, B 1);
tuple_input!(A 0, B 1, C 2);
tuple_input!(A 0, B 1, C 2, D 3);
