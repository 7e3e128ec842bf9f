//! The discrete controller as code for a target: the observer and control law that
//! [`crate::analysis::simulate`] runs, with its coefficients, as C99 (`controller.h`,
//! `controller.c`), a `no_std` Rust module (`controller.rs`) and `coefficients.json`.
//!
//! The generated `step` performs the simulator's floating-point operations in the simulator's
//! order (complex first-order sections written out in real arithmetic as num-complex does), so
//! in double precision it returns the simulator's `u` up to the summation order of the
//! Grünwald–Letnikov memory (the simulator sums by FFT, the target directly). Grünwald–Letnikov
//! keeps a finite memory of `L` samples (short-memory principle); the weights `g_i` of
//! `s^mu` have one sign for `i >= 2` and sum to 0, so the neglected tail is
//! `sum_(i > L) |g_i| = |sum_(i <= L) g_i|`, and the memory sum is off by at most that times
//! `max |z1|` (reported as `truncation_bound`).

use crate::analysis::simulate::SimConfig;
use crate::error::{Error, Result};
use crate::math::fractional::{gl_weights, FracFilter, FracMethod};
use crate::model::Controller;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Arithmetic of the exported code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    /// `double` / `f64`.
    F64,
    /// `float` / `f32` (coefficients rounded to single precision).
    F32,
}

impl Precision {
    fn c_type(self) -> &'static str {
        match self {
            Precision::F64 => "double",
            Precision::F32 => "float",
        }
    }
    /// A C literal of `x` in this precision (shortest round-trip form, so exact).
    fn literal(self, x: f64) -> String {
        match self {
            Precision::F64 => format!("{x:?}"),
            Precision::F32 => format!("{:?}f", x as f32),
        }
    }
}

/// The section coefficients `b0, b1, a1` (complex, as re/im).
#[derive(Debug, Clone, Serialize)]
pub struct Section {
    /// `b0` (re, im).
    pub b0: [f64; 2],
    /// `b1` (re, im).
    pub b1: [f64; 2],
    /// `a1` (re, im): `y_n = b0 v_n + b1 v_(n-1) - a1 y_(n-1)`.
    pub a1: [f64; 2],
}

/// An IIR approximation of `s^alpha`: `gain`, then the sections in cascade.
#[derive(Debug, Clone, Serialize)]
pub struct Filter {
    /// `alpha` (`mu` for IFADRC's derivative, `-mu` for FADRC's integrals).
    pub alpha: f64,
    /// Input gain.
    pub gain: f64,
    /// First-order sections (complex coefficients come in conjugate pairs; only the real part
    /// of the output is used).
    pub sections: Vec<Section>,
}

/// Every coefficient of an exported controller.
#[derive(Debug, Clone, Serialize)]
pub struct Coefficients {
    /// The controller.
    pub controller: Controller,
    /// Order the observer assumes.
    pub mu: f64,
    /// Sampling rate (Hz) and step `dt = 1/fs`.
    pub fs: f64,
    /// See `fs`.
    pub dt: f64,
    /// The approximation of `s^mu`.
    pub method: FracMethod,
    /// Arithmetic.
    pub precision: Precision,
    /// Control law `u0 = K (v - z1)`, `u = (u0 - compensation) / b`.
    #[serde(rename = "K")]
    pub k: f64,
    /// See `K`.
    pub b: f64,
    /// Observer gains.
    pub beta1: f64,
    /// See `beta1`.
    pub beta2: f64,
    /// `dt^mu` (Grünwald–Letnikov).
    pub tmu: f64,
    /// Grünwald–Letnikov memory length `L` (samples), if GL.
    pub memory: Option<usize>,
    /// `g_0 .. g_L` (GL).
    pub gl_weights: Vec<f64>,
    /// `sum_(i > L) |g_i|`: the memory sum's error is at most this times `max |x|` (GL).
    pub truncation_bound: Option<f64>,
    /// The filters (Oustaloup, CFE): one for IFADRC's `s^mu`, two for FADRC's `s^-mu`.
    pub filters: Vec<Filter>,
    /// Size of the state in scalars of `precision` (besides one step counter).
    pub state_scalars: usize,
}

/// Default Grünwald–Letnikov memory (samples) when none is given: 0.1 s at 8 kHz.
pub const DEFAULT_MEMORY: usize = 800;

impl Coefficients {
    /// The controller of `cfg` (its controller, order, gains, `fs` and method) at `precision`,
    /// with a GL memory of `memory` samples (default [`DEFAULT_MEMORY`]).
    pub fn new(cfg: &SimConfig, memory: Option<usize>, precision: Precision) -> Result<Self> {
        cfg.validate()?;
        let dt = 1.0 / cfg.fs;
        let mu = cfg.mu;
        let p = cfg.params;
        let gl = cfg.method == FracMethod::Gl && cfg.controller != Controller::Iadrc;
        let memory = gl.then(|| memory.unwrap_or(DEFAULT_MEMORY));
        if let Some(l) = memory {
            if !(1..=1_000_000).contains(&l) {
                return Err(Error::invalid(
                    "memory",
                    l,
                    "1 <= memory <= 1000000 samples",
                ));
            }
        }
        let weights = memory.map(|l| gl_weights(mu, l + 1)).unwrap_or_default();
        let truncation_bound = memory.map(|_| weights.iter().sum::<f64>().abs());
        let alpha = match cfg.controller {
            Controller::Fadrc => -mu,
            _ => mu,
        };
        let count = match cfg.controller {
            Controller::Iadrc => 0,
            Controller::Fadrc => 2,
            Controller::Ifadrc => 1,
        };
        let mut filters = Vec::new();
        if !gl {
            if let Some(f) = FracFilter::for_method(cfg.method, alpha, dt)? {
                let (gain, sections) = f.coefficients();
                let sections = sections
                    .iter()
                    .map(|[b0, b1, a1]| Section {
                        b0: [b0.re, b0.im],
                        b1: [b1.re, b1.im],
                        a1: [a1.re, a1.im],
                    })
                    .collect::<Vec<_>>();
                for _ in 0..count {
                    filters.push(Filter {
                        alpha,
                        gain,
                        sections: sections.clone(),
                    });
                }
            }
        }
        let history = memory.map_or(0, |l| l * count);
        let state_scalars =
            4 + history + filters.iter().map(|f| 4 * f.sections.len()).sum::<usize>();
        Ok(Coefficients {
            controller: cfg.controller,
            mu,
            fs: cfg.fs,
            dt,
            method: cfg.method,
            precision,
            k: p.k,
            b: p.b,
            beta1: p.beta1,
            beta2: p.beta2,
            tmu: dt.powf(mu),
            memory,
            gl_weights: weights,
            truncation_bound,
            filters,
            state_scalars,
        })
    }

    fn history_inputs(&self) -> usize {
        if self.memory.is_none() {
            return 0;
        }
        match self.controller {
            Controller::Fadrc => 2,
            _ => 1,
        }
    }

    /// `controller.h`: the state type and the two functions.
    pub fn c_header(&self) -> String {
        let real = self.precision.c_type();
        let mut h = String::new();
        let _ = writeln!(
            h,
            "/* {} at {} Hz, {} ({}): generated by foadrc {}; see coefficients.json. */",
            self.controller.name().to_uppercase(),
            self.fs,
            method_name(self.method),
            real,
            env!("CARGO_PKG_VERSION")
        );
        h.push_str("#ifndef FOADRC_CONTROLLER_H\n#define FOADRC_CONTROLLER_H\n\n");
        let _ = writeln!(h, "typedef {real} foadrc_real;");
        if let Some(l) = self.memory {
            let _ = writeln!(h, "#define FOADRC_MEMORY {l}");
        }
        let sections = self.filters.first().map_or(0, |f| f.sections.len());
        if sections > 0 {
            let _ = writeln!(h, "#define FOADRC_SECTIONS {sections}");
        }
        h.push_str("\n/* The whole state: static size, no allocation. */\n");
        h.push_str("typedef struct foadrc_state {\n");
        h.push_str("    foadrc_real z1, z2, rhs1, rhs2;\n    unsigned long k;\n");
        if self.memory.is_some() {
            let _ = writeln!(
                h,
                "    foadrc_real history[{}][FOADRC_MEMORY];\n    unsigned long pos;",
                self.history_inputs()
            );
        }
        if sections > 0 {
            let _ = writeln!(
                h,
                "    foadrc_real filter[{}][FOADRC_SECTIONS][4];",
                self.filters.len()
            );
        }
        h.push_str("} foadrc_state;\n\n");
        h.push_str("/* Zero state (the loop at rest). */\nvoid foadrc_init(foadrc_state *s);\n");
        h.push_str("/* The samples v(t_n), y(t_n) in; the u applied on [t_n, t_(n+1)) out. */\n");
        h.push_str("foadrc_real foadrc_step(foadrc_state *s, foadrc_real v, foadrc_real y);\n\n");
        h.push_str("#endif\n");
        h
    }

    /// `controller.c`: C99, no allocation, no library function.
    pub fn c_source(&self) -> String {
        let prec = self.precision;
        let lit = |x: f64| prec.literal(x);
        let mut c = String::new();
        c.push_str("/* Generated by foadrc: the update of `foadrc simulate`, operation for operation. */\n");
        c.push_str("#include \"controller.h\"\n\n");
        c.push_str("typedef foadrc_real real;\n\n");
        let uses_dt = self.controller != Controller::Fadrc;
        let uses_tmu = self.memory.is_some();
        for (name, v, used) in [
            ("K", self.k, true),
            ("B", self.b, true),
            ("BETA1", self.beta1, true),
            ("BETA2", self.beta2, true),
            ("DT", self.dt, uses_dt),
            ("TMU", self.tmu, uses_tmu),
        ] {
            if used {
                let _ = writeln!(c, "static const real {name} = {};", lit(v));
            }
        }
        if self.memory.is_some() {
            let _ = writeln!(c, "\n/* Grünwald-Letnikov weights g_0 .. g_L of s^mu. */");
            let _ = writeln!(c, "static const real G[FOADRC_MEMORY + 1] = {{");
            for g in &self.gl_weights {
                let _ = writeln!(c, "    {},", lit(*g));
            }
            c.push_str("};\n\n");
            c.push_str(GL_C);
        }
        if let Some(f) = self.filters.first() {
            let _ = writeln!(
                c,
                "\n/* s^{} as gain and first-order sections {{b0, b1, a1}} (re, im). */",
                f.alpha
            );
            let _ = writeln!(c, "static const real GAIN = {};", lit(f.gain));
            c.push_str("static const real SECTION[FOADRC_SECTIONS][6] = {\n");
            for s in &f.sections {
                let v = [s.b0[0], s.b0[1], s.b1[0], s.b1[1], s.a1[0], s.a1[1]];
                let items: Vec<String> = v.iter().map(|x| lit(*x)).collect();
                let _ = writeln!(c, "    {{{}}},", items.join(", "));
            }
            c.push_str("};\n\n");
            c.push_str(FILTER_C);
        }
        c.push_str(
            "\nvoid foadrc_init(foadrc_state *s)\n{\n    unsigned char *p = (unsigned char *)s;\n    unsigned long i;\n    for (i = 0; i < sizeof *s; i++)\n        p[i] = 0;\n}\n\n",
        );
        let gl = self.memory.is_some();
        c.push_str("real foadrc_step(foadrc_state *s, real v, real y)\n{\n");
        match self.controller {
            Controller::Iadrc => c.push_str(IADRC_C),
            Controller::Fadrc => {
                c.push_str("    real z1, z2, u0, u;\n    if (s->k > 0) {\n");
                if gl {
                    c.push_str(
                        "        s->z1 = TMU * s->rhs1 - gl_past(s->history[0], s->pos, s->k);\n",
                    );
                    c.push_str(
                        "        s->z2 = TMU * s->rhs2 - gl_past(s->history[1], s->pos, s->k);\n",
                    );
                } else {
                    c.push_str("        s->z1 = filter_step(s->filter[0], s->rhs1);\n");
                    c.push_str("        s->z2 = filter_step(s->filter[1], s->rhs2);\n");
                }
                c.push_str("    }\n    z1 = s->z1;\n    z2 = s->z2;\n    u0 = K * (v - z1);\n    u = (u0 - z2) / B;\n");
                c.push_str("    s->rhs1 = z2 + B * u + BETA1 * (y - z1);\n    s->rhs2 = BETA2 * (y - z1);\n");
                if gl {
                    c.push_str(
                        "    s->history[0][s->pos] = z1;\n    s->history[1][s->pos] = z2;\n",
                    );
                    c.push_str("    s->pos = (s->pos + 1) % FOADRC_MEMORY;\n");
                }
                c.push_str("    s->k++;\n    return u;\n}\n");
            }
            Controller::Ifadrc => {
                c.push_str("    real z1 = s->z1, z2 = s->z2, dmu, u0, z1dot, q_hat, u, d2;\n");
                if gl {
                    c.push_str("    dmu = (z1 + gl_past(s->history[0], s->pos, s->k)) / TMU;\n");
                } else {
                    c.push_str("    dmu = filter_step(s->filter[0], z1);\n");
                }
                c.push_str("    u0 = K * (v - z1);\n    z1dot = u0 + BETA1 * (y - z1);\n    q_hat = z1dot - dmu;\n");
                c.push_str("    u = (u0 - z2 - q_hat) / B;\n");
                if gl {
                    c.push_str("    s->history[0][s->pos] = z1;\n    s->pos = (s->pos + 1) % FOADRC_MEMORY;\n");
                }
                c.push_str(
                    "    d2 = BETA2 * (y - z1);\n    s->z1 += DT * z1dot;\n    s->z2 += DT * d2;\n",
                );
                c.push_str("    s->k++;\n    return u;\n}\n");
            }
        }
        c
    }

    /// `controller.rs`: the same step as a `no_std` Rust module (no allocation, no `std`, no
    /// float function): `let mut s = State::new(); let u = step(&mut s, v, y);`.
    pub fn rust_module(&self) -> String {
        let prec = self.precision;
        let real = match prec {
            Precision::F64 => "f64",
            Precision::F32 => "f32",
        };
        let lit = |x: f64| match prec {
            Precision::F64 => format!("{x:?}"),
            Precision::F32 => format!("{:?}", x as f32),
        };
        let gl = self.memory.is_some();
        let sections = self.filters.first().map_or(0, |f| f.sections.len());
        let mut r = String::new();
        let _ = writeln!(
            r,
            "//! {} at {} Hz, {} ({real}): generated by foadrc {}; see coefficients.json.\n\
             //! The update of `foadrc simulate`, operation for operation; `no_std`, no allocation.\n",
            self.controller.name().to_uppercase(),
            self.fs,
            method_name(self.method),
            env!("CARGO_PKG_VERSION")
        );
        let _ = writeln!(
            r,
            "/// The arithmetic of this controller.\npub type Real = {real};\n"
        );
        let uses_dt = self.controller != Controller::Fadrc;
        for (name, v, used) in [
            ("K", self.k, true),
            ("B", self.b, true),
            ("BETA1", self.beta1, true),
            ("BETA2", self.beta2, true),
            ("DT", self.dt, uses_dt),
            ("TMU", self.tmu, gl),
        ] {
            if used {
                let _ = writeln!(r, "const {name}: Real = {};", lit(v));
            }
        }
        if let Some(l) = self.memory {
            let _ = writeln!(
                r,
                "/// Grünwald–Letnikov memory (samples).\npub const MEMORY: usize = {l};"
            );
            let _ = writeln!(r, "static G: [Real; MEMORY + 1] = [");
            for g in &self.gl_weights {
                let _ = writeln!(r, "    {},", lit(*g));
            }
            r.push_str("];\n");
        }
        if let Some(f) = self.filters.first() {
            let _ = writeln!(r, "const SECTIONS: usize = {sections};");
            let _ = writeln!(r, "const GAIN: Real = {};", lit(f.gain));
            r.push_str("/// `{b0, b1, a1}` (re, im) of each first-order section.\nstatic SECTION: [[Real; 6]; SECTIONS] = [\n");
            for s in &f.sections {
                let v = [s.b0[0], s.b0[1], s.b1[0], s.b1[1], s.a1[0], s.a1[1]];
                let items: Vec<String> = v.iter().map(|x| lit(*x)).collect();
                let _ = writeln!(r, "    [{}],", items.join(", "));
            }
            r.push_str("];\n");
        }
        let history = self.history_inputs();
        let uses_rhs = self.controller == Controller::Fadrc;
        let uses_k = uses_rhs || gl;
        r.push_str("\n/// The whole state (static size).\n#[derive(Clone)]\npub struct State {\n    z1: Real,\n    z2: Real,\n");
        if uses_rhs {
            r.push_str("    rhs1: Real,\n    rhs2: Real,\n");
        }
        if uses_k {
            r.push_str("    k: u64,\n");
        }
        if gl {
            let _ = writeln!(
                r,
                "    history: [[Real; MEMORY]; {history}],\n    pos: usize,"
            );
        }
        if sections > 0 {
            let _ = writeln!(
                r,
                "    filter: [[[Real; 4]; SECTIONS]; {}],",
                self.filters.len()
            );
        }
        r.push_str("}\n\nimpl State {\n    /// The loop at rest.\n    pub const fn new() -> State {\n        State {\n            z1: 0.0,\n            z2: 0.0,\n");
        if uses_rhs {
            r.push_str("            rhs1: 0.0,\n            rhs2: 0.0,\n");
        }
        if uses_k {
            r.push_str("            k: 0,\n");
        }
        if gl {
            let _ = writeln!(
                r,
                "            history: [[0.0; MEMORY]; {history}],\n            pos: 0,"
            );
        }
        if sections > 0 {
            let _ = writeln!(
                r,
                "            filter: [[[0.0; 4]; SECTIONS]; {}],",
                self.filters.len()
            );
        }
        r.push_str("        }\n    }\n}\n\nimpl Default for State {\n    fn default() -> State {\n        State::new()\n    }\n}\n");
        if gl {
            r.push_str(GL_RS);
        }
        if sections > 0 {
            r.push_str(FILTER_RS);
        }
        r.push_str("\n/// The samples `v(t_n)`, `y(t_n)` in; the `u` applied on `[t_n, t_(n+1))` out.\npub fn step(s: &mut State, v: Real, y: Real) -> Real {\n");
        match self.controller {
            Controller::Iadrc => r.push_str(IADRC_RS),
            Controller::Fadrc => {
                r.push_str("    if s.k > 0 {\n");
                if gl {
                    r.push_str(
                        "        s.z1 = TMU * s.rhs1 - gl_past(&s.history[0], s.pos, s.k);\n",
                    );
                    r.push_str(
                        "        s.z2 = TMU * s.rhs2 - gl_past(&s.history[1], s.pos, s.k);\n",
                    );
                } else {
                    r.push_str("        s.z1 = filter_step(&mut s.filter[0], s.rhs1);\n");
                    r.push_str("        s.z2 = filter_step(&mut s.filter[1], s.rhs2);\n");
                }
                r.push_str("    }\n    let (z1, z2) = (s.z1, s.z2);\n    let u0 = K * (v - z1);\n    let u = (u0 - z2) / B;\n");
                r.push_str(
                    "    s.rhs1 = z2 + B * u + BETA1 * (y - z1);\n    s.rhs2 = BETA2 * (y - z1);\n",
                );
                if gl {
                    r.push_str("    s.history[0][s.pos] = z1;\n    s.history[1][s.pos] = z2;\n    s.pos = (s.pos + 1) % MEMORY;\n");
                }
                r.push_str("    s.k += 1;\n    u\n}\n");
            }
            Controller::Ifadrc => {
                r.push_str("    let (z1, z2) = (s.z1, s.z2);\n");
                if gl {
                    r.push_str("    let dmu = (z1 + gl_past(&s.history[0], s.pos, s.k)) / TMU;\n");
                } else {
                    r.push_str("    let dmu = filter_step(&mut s.filter[0], z1);\n");
                }
                r.push_str("    let u0 = K * (v - z1);\n    let z1dot = u0 + BETA1 * (y - z1);\n    let q_hat = z1dot - dmu;\n");
                r.push_str("    let u = (u0 - z2 - q_hat) / B;\n");
                if gl {
                    r.push_str(
                        "    s.history[0][s.pos] = z1;\n    s.pos = (s.pos + 1) % MEMORY;\n",
                    );
                }
                r.push_str("    let d2 = BETA2 * (y - z1);\n    s.z1 += DT * z1dot;\n    s.z2 += DT * d2;\n");
                r.push_str("    s.k += 1;\n    u\n}\n");
            }
        }
        if !uses_k {
            r = r.replace("    s.k += 1;\n", "");
        }
        r
    }

    /// Write `controller.h`, `controller.c`, `controller.rs` and `coefficients.json` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let json = serde_json::to_string_pretty(self)
            .map_err(|e| Error::Numerical(format!("JSON output: {e}")))?;
        let files = [
            ("controller.h", self.c_header()),
            ("controller.c", self.c_source()),
            ("controller.rs", self.rust_module()),
            ("coefficients.json", json + "\n"),
        ];
        let mut paths = Vec::new();
        for (name, text) in files {
            let path = dir.join(name);
            crate::io::write_atomic(&path, &text)?;
            paths.push(path);
        }
        Ok(paths)
    }
}

/// The method in words (for headers and summaries).
pub fn method_name(m: FracMethod) -> String {
    match m {
        FracMethod::Gl => "Grünwald-Letnikov".into(),
        FracMethod::Oustaloup { order, lo, hi } => {
            format!("Oustaloup N = {order} on [{lo}, {hi}] rad/s")
        }
        FracMethod::Cfe { order } => format!("CFE of the Tustin operator, order {order}"),
    }
}

const IADRC_C: &str = "    real z1 = s->z1, z2 = s->z2;
    real u0 = K * (v - z1);
    real u = (u0 - z2) / B;
    real d1 = z2 + B * u + BETA1 * (y - z1);
    real d2 = BETA2 * (y - z1);
    s->z1 += DT * d1;
    s->z2 += DT * d2;
    s->k++;
    return u;
}
";

const GL_C: &str = "/* sum_(i = 1 .. min(k, L)) g_i x_(k-i); history[pos] is the next slot. */
static real gl_past(const real *history, unsigned long pos, unsigned long k)
{
    real acc = 0;
    unsigned long i, n = k < FOADRC_MEMORY ? k : FOADRC_MEMORY;
    for (i = 1; i <= n; i++)
        acc += G[i] * history[(pos + FOADRC_MEMORY - i) % FOADRC_MEMORY];
    return acc;
}
";

const FILTER_C: &str = "/* One sample through the cascade; state per section {v_re, v_im, y_re, y_im} of the last step. */
static real filter_step(real st[FOADRC_SECTIONS][4], real x)
{
    real vr = x * GAIN, vi = 0;
    int k;
    for (k = 0; k < FOADRC_SECTIONS; k++) {
        const real *c = SECTION[k];
        real t0r = c[0] * vr - c[1] * vi, t0i = c[0] * vi + c[1] * vr;
        real t1r = c[2] * st[k][0] - c[3] * st[k][1], t1i = c[2] * st[k][1] + c[3] * st[k][0];
        real t2r = c[4] * st[k][2] - c[5] * st[k][3], t2i = c[4] * st[k][3] + c[5] * st[k][2];
        real yr = t0r + t1r - t2r, yi = t0i + t1i - t2i;
        st[k][0] = vr;
        st[k][1] = vi;
        st[k][2] = yr;
        st[k][3] = yi;
        vr = yr;
        vi = yi;
    }
    return vr;
}
";

const IADRC_RS: &str = "    let (z1, z2) = (s.z1, s.z2);
    let u0 = K * (v - z1);
    let u = (u0 - z2) / B;
    let d1 = z2 + B * u + BETA1 * (y - z1);
    let d2 = BETA2 * (y - z1);
    s.z1 += DT * d1;
    s.z2 += DT * d2;
    s.k += 1;
    u
}
";

const GL_RS: &str = "
/// `sum_(i = 1 .. min(k, L)) g_i x_(k-i)`; `history[pos]` is the next slot.
fn gl_past(history: &[Real; MEMORY], pos: usize, k: u64) -> Real {
    let n = if k < MEMORY as u64 { k as usize } else { MEMORY };
    let mut acc: Real = 0.0;
    for i in 1..=n {
        acc += G[i] * history[(pos + MEMORY - i) % MEMORY];
    }
    acc
}
";

const FILTER_RS: &str = "
/// One sample through the cascade; per section `{v_re, v_im, y_re, y_im}` of the last step.
fn filter_step(st: &mut [[Real; 4]; SECTIONS], x: Real) -> Real {
    let (mut vr, mut vi): (Real, Real) = (x * GAIN, 0.0);
    for (c, st) in SECTION.iter().zip(st.iter_mut()) {
        let (t0r, t0i) = (c[0] * vr - c[1] * vi, c[0] * vi + c[1] * vr);
        let (t1r, t1i) = (c[2] * st[0] - c[3] * st[1], c[2] * st[1] + c[3] * st[0]);
        let (t2r, t2i) = (c[4] * st[2] - c[5] * st[3], c[4] * st[3] + c[5] * st[2]);
        let (yr, yi) = (t0r + t1r - t2r, t0i + t1i - t2i);
        *st = [vr, vi, yr, yi];
        vr = yr;
        vi = yi;
    }
    vr
}
";

/// The exported controller run in Rust, operation for operation as the generated code, in its
/// precision: single precision is emulated exactly (each `+ - * /` done in `f64` and rounded to
/// `f32`, which is the correctly rounded `f32` result since 53 >= 2 x 24 + 2). For closed-loop
/// runs of the target's arithmetic ([`crate::analysis::simulate::simulate_with_controller`]).
#[derive(Debug, Clone)]
pub struct Target {
    controller: Controller,
    single: bool,
    k: f64,
    b: f64,
    beta1: f64,
    beta2: f64,
    dt: f64,
    tmu: f64,
    g: Vec<f64>,
    gain: f64,
    sections: Vec<[f64; 6]>,
    z1: f64,
    z2: f64,
    rhs1: f64,
    rhs2: f64,
    steps: u64,
    history: Vec<Vec<f64>>,
    pos: usize,
    filter: Vec<Vec<[f64; 4]>>,
}

impl Target {
    /// The controller of `c`, at rest.
    pub fn new(c: &Coefficients) -> Target {
        let single = c.precision == Precision::F32;
        let q = |x: f64| if single { x as f32 as f64 } else { x };
        let memory = c.memory.unwrap_or(0);
        let (gain, sections) = c.filters.first().map_or((0.0, vec![]), |f| {
            let s = f
                .sections
                .iter()
                .map(|s| [s.b0[0], s.b0[1], s.b1[0], s.b1[1], s.a1[0], s.a1[1]].map(q))
                .collect();
            (q(f.gain), s)
        });
        Target {
            controller: c.controller,
            single,
            k: q(c.k),
            b: q(c.b),
            beta1: q(c.beta1),
            beta2: q(c.beta2),
            dt: q(c.dt),
            tmu: q(c.tmu),
            g: c.gl_weights.iter().map(|&g| q(g)).collect(),
            gain,
            z1: 0.0,
            z2: 0.0,
            rhs1: 0.0,
            rhs2: 0.0,
            steps: 0,
            history: vec![vec![0.0; memory]; c.history_inputs()],
            pos: 0,
            filter: vec![vec![[0.0; 4]; sections.len()]; c.filters.len()],
            sections,
        }
    }

    /// One sample: `v(t_n)`, `y(t_n)` in (rounded to the precision), `u` out.
    pub fn step(&mut self, v: f64, y: f64) -> f64 {
        let r = self.rounding();
        let (v, y) = (r(v), r(y));
        let (k, b, beta1, beta2, dt) = (self.k, self.b, self.beta1, self.beta2, self.dt);
        let gl = !self.history.is_empty();
        let u = match self.controller {
            Controller::Iadrc => {
                let (z1, z2) = (self.z1, self.z2);
                let u0 = r(k * r(v - z1));
                let u = r(r(u0 - z2) / b);
                let d1 = r(r(z2 + r(b * u)) + r(beta1 * r(y - z1)));
                let d2 = r(beta2 * r(y - z1));
                self.z1 = r(z1 + r(dt * d1));
                self.z2 = r(z2 + r(dt * d2));
                u
            }
            Controller::Fadrc => {
                if self.steps > 0 {
                    if gl {
                        self.z1 = r(r(self.tmu * self.rhs1) - self.past(0));
                        self.z2 = r(r(self.tmu * self.rhs2) - self.past(1));
                    } else {
                        self.z1 = self.filter_step(0, self.rhs1);
                        self.z2 = self.filter_step(1, self.rhs2);
                    }
                }
                let (z1, z2) = (self.z1, self.z2);
                let u0 = r(k * r(v - z1));
                let u = r(r(u0 - z2) / b);
                self.rhs1 = r(r(z2 + r(b * u)) + r(beta1 * r(y - z1)));
                self.rhs2 = r(beta2 * r(y - z1));
                if gl {
                    self.history[0][self.pos] = z1;
                    self.history[1][self.pos] = z2;
                    self.pos = (self.pos + 1) % self.history[0].len();
                }
                u
            }
            Controller::Ifadrc => {
                let (z1, z2) = (self.z1, self.z2);
                let dmu = if gl {
                    r(r(z1 + self.past(0)) / self.tmu)
                } else {
                    self.filter_step(0, z1)
                };
                let u0 = r(k * r(v - z1));
                let z1dot = r(u0 + r(beta1 * r(y - z1)));
                let q_hat = r(z1dot - dmu);
                let u = r(r(r(u0 - z2) - q_hat) / b);
                if gl {
                    self.history[0][self.pos] = z1;
                    self.pos = (self.pos + 1) % self.history[0].len();
                }
                let d2 = r(beta2 * r(y - z1));
                self.z1 = r(z1 + r(dt * z1dot));
                self.z2 = r(z2 + r(dt * d2));
                u
            }
        };
        self.steps += 1;
        u
    }

    /// Rounding of one operation's result to the target's precision.
    fn rounding(&self) -> impl Fn(f64) -> f64 {
        let single = self.single;
        move |x| if single { x as f32 as f64 } else { x }
    }

    /// `sum_(i = 1 .. min(k, L)) g_i x_(k-i)` of input `j`, in the generated code's order.
    fn past(&self, j: usize) -> f64 {
        let r = self.rounding();
        let h = &self.history[j];
        let memory = h.len();
        let n = (self.steps as usize).min(memory);
        let mut acc = 0.0;
        for i in 1..=n {
            acc = r(acc + r(self.g[i] * h[(self.pos + memory - i) % memory]));
        }
        acc
    }

    fn filter_step(&mut self, f: usize, x: f64) -> f64 {
        let r = self.rounding();
        let (mut vr, mut vi) = (r(x * self.gain), 0.0);
        for (c, st) in self.sections.iter().zip(self.filter[f].iter_mut()) {
            let t0r = r(r(c[0] * vr) - r(c[1] * vi));
            let t0i = r(r(c[0] * vi) + r(c[1] * vr));
            let t1r = r(r(c[2] * st[0]) - r(c[3] * st[1]));
            let t1i = r(r(c[2] * st[1]) + r(c[3] * st[0]));
            let t2r = r(r(c[4] * st[2]) - r(c[5] * st[3]));
            let t2i = r(r(c[4] * st[3]) + r(c[5] * st[2]));
            let (yr, yi) = (r(r(t0r + t1r) - t2r), r(r(t0i + t1i) - t2i));
            *st = [vr, vi, yr, yi];
            vr = yr;
            vi = yi;
        }
        vr
    }
}

/// The step response with the exported controller in the loop at `precision` against
/// `simulate`'s (double precision, full memory) on the horizon of `cfg`.
#[derive(Debug, Clone, Serialize)]
pub struct QuantisationReport {
    /// Horizon (s).
    pub t_end: f64,
    /// Largest `|y_target - y_simulate|` over the horizon.
    pub max_abs_dy: f64,
    /// Largest `|u_target - u_simulate|` over the horizon.
    pub max_abs_du: f64,
    /// Largest `|y_simulate|` (for scale).
    pub max_abs_y: f64,
    /// Whether the loop with the target's controller diverged, and when (s).
    pub diverged_at: Option<f64>,
}

/// Re-run the step response of `cfg` with the controller of `c` (its precision and memory) in
/// the loop, and compare it with [`crate::analysis::simulate::simulate`].
pub fn quantisation(cfg: &SimConfig, c: &Coefficients) -> Result<QuantisationReport> {
    use crate::analysis::simulate::{simulate, simulate_with_controller};
    let reference = simulate(cfg)?;
    let mut target = Target::new(c);
    let v = cfg.reference;
    let run = simulate_with_controller(cfg, |_, y| target.step(v, y))?;
    let max_diff = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0f64, f64::max)
    };
    Ok(QuantisationReport {
        t_end: cfg.t_end,
        max_abs_dy: max_diff(&run.y, &reference.y),
        max_abs_du: max_diff(&run.u, &reference.u),
        max_abs_y: reference.y.iter().fold(0.0f64, |m, y| m.max(y.abs())),
        diverged_at: run.diverged_at,
    })
}
