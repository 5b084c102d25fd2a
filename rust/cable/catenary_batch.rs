//! Element-wise batches of the single-cable models of [`super::catenary`] (1-D arrays of
//! spans, tensions, lengths), on the row driver.

use super::catenary::{
    catenary_dv_dh, catenary_from_h, catenary_from_length, elastic_endpoint, elastic_jacobian, elastic_stretched_length,
    Catenary,
};
use crate::batch::{self, Done, Exec, Flat};
use crate::status::Status;
use crate::Result;

crate::row_outputs! {
    /// Element-wise catenaries (fields of [`Catenary`], plus `dV/dH` and the state code).
    pub struct CatenaryOut / CatenaryBatch () {
        k: f64 = [],
        c1: f64 = [],
        c2: f64 = [],
        u: f64 = [],
        m: f64 = [],
        length: f64 = [],
        chord: f64 = [],
        slope_base: f64 = [],
        slope_platform: f64 = [],
        v as "V": f64 = [],
        v_base as "V_base": f64 = [],
        t_platform as "T_platform": f64 = [],
        t_base as "T_base": f64 = [],
        sag: f64 = [],
        x_sag: f64 = [],
        x_low: f64 = [],
        z_low: f64 = [],
        x_centroid: f64 = [],
        platform_share: f64 = [],
        big_h as "H": f64 = [],
        /// dV/dH at fixed span (NaN where H ≤ 0 or s ≤ 0).
        dv_dh as "dV_dH": f64 = [],
        /// [`super::catenary::CableState`] code.
        state: u8 = [],
    }
}

fn write(c: &Catenary, dv: f64, o: &mut CatenaryOut<'_>) -> Status {
    o.k[0] = c.k;
    o.c1[0] = c.c1;
    o.c2[0] = c.c2;
    o.u[0] = c.u;
    o.m[0] = c.m;
    o.length[0] = c.length;
    o.chord[0] = c.chord;
    o.slope_base[0] = c.slope_base;
    o.slope_platform[0] = c.slope_platform;
    o.v[0] = c.v;
    o.v_base[0] = c.v_base;
    o.t_platform[0] = c.t_platform;
    o.t_base[0] = c.t_base;
    o.sag[0] = c.sag;
    o.x_sag[0] = c.x_sag;
    o.x_low[0] = c.x_low;
    o.z_low[0] = c.z_low;
    o.x_centroid[0] = c.x_centroid;
    o.platform_share[0] = c.platform_share;
    o.big_h[0] = c.big_h;
    o.dv_dh[0] = dv;
    o.state[0] = c.state.code();
    Status::Ok
}

fn four<'a>(names: [&str; 4], a: [&'a [f64]; 4]) -> Result<(Flat<'a>, Flat<'a>, Flat<'a>, Flat<'a>)> {
    let n = a[0].len();
    Ok((
        Flat::with_rows(names[0], a[0], n, 1)?,
        Flat::with_rows(names[1], a[1], n, 1)?,
        Flat::with_rows(names[2], a[2], n, 1)?,
        Flat::with_rows(names[3], a[3], n, 1)?,
    ))
}

/// Inextensible catenaries from H (Su Eqs. 5-7), element-wise over `s, h, H, q`.
pub fn catenary_from_h_into(exec: &Exec<'_>, s: &[f64], h: &[f64], big_h: &[f64], q: &[f64], out: CatenaryOut<'_>, status: &mut [u8]) -> Result<Done> {
    let input = four(["s", "h", "H", "q"], [s, h, big_h, q])?;
    batch::run(exec, &input, out, status, || (), |_, (s, h, hh, q), mut o| {
        let (s, h, hh, q) = (s[0], h[0], hh[0], q[0]);
        let dv = if hh > 0.0 && s > 0.0 { catenary_dv_dh(s, h, hh, q) } else { f64::NAN };
        let (c, dv) = catenary_from_h(s, h, hh, q).with_dv_dh(dv);
        write(&c, dv, &mut o)
    })
}

/// Inverse problem element-wise: catenaries of length `L` over spans `(s, h)`.
pub fn catenary_from_length_into(exec: &Exec<'_>, s: &[f64], h: &[f64], l: &[f64], q: &[f64], out: CatenaryOut<'_>, status: &mut [u8]) -> Result<Done> {
    let input = four(["s", "h", "L", "q"], [s, h, l, q])?;
    batch::run(exec, &input, out, status, || (), |_, (s, h, l, q), mut o| {
        let c = catenary_from_length(s[0], h[0], l[0], q[0]);
        let dv = if c.big_h > 0.0 && c.big_h.is_finite() && c.s > 0.0 { catenary_dv_dh(c.s, c.h, c.big_h, c.q) } else { f64::NAN };
        let (c, dv) = c.with_dv_dh(dv);
        write(&c, dv, &mut o)
    })
}

crate::row_outputs! {
    /// Element-wise elastic catenary (Irvine) end points.
    pub struct ElasticOut / ElasticBatch () {
        /// Horizontal span s.
        s: f64 = [],
        /// Vertical rise h.
        h: f64 = [],
        /// (2, 3) ∂(s, h)/∂(H, V, L0).
        jacobian: f64 = [2, 3],
        /// Stretched length.
        stretched: f64 = [],
    }
}

/// Elastic catenary element-wise over `H, V, L0, q, EA` (EA = inf: inextensible).
#[allow(clippy::too_many_arguments)]
pub fn elastic_catenary_into(
    exec: &Exec<'_>,
    big_h: &[f64],
    v: &[f64],
    l0: &[f64],
    q: &[f64],
    ea: &[f64],
    out: ElasticOut<'_>,
    status: &mut [u8],
) -> Result<Done> {
    let n = big_h.len();
    let input = (four(["H", "V", "L0", "q"], [big_h, v, l0, q])?, Flat::with_rows("EA", ea, n, 1)?);
    batch::run(exec, &input, out, status, || (), |_, ((hh, vv, ll, q), ea), mut o| {
        let (hh, vv, ll, q, ea) = (hh[0], vv[0], ll[0], q[0], ea[0]);
        let (a, b) = elastic_endpoint(hh, vv, ll, q, ea);
        o.s[0] = a;
        o.h[0] = b;
        let j = elastic_jacobian(hh, vv, ll, q, ea);
        o.jacobian[..3].copy_from_slice(&j[0]);
        o.jacobian[3..].copy_from_slice(&j[1]);
        o.stretched[0] = elastic_stretched_length(hh, vv, ll, q, ea);
        Status::Ok
    })
}
