//! Fuzzing the parsers on stable Rust: random and mutated inputs, zero panics, every rejection a
//! clear error (the plant parser's name the column).
//!
//! Inputs come from a grammar (valid-looking expressions) and from mutations of those and of
//! valid seeds: byte insertions, deletions, replacements from an alphabet of the syntax's own
//! characters (plus non-ASCII and control characters), truncations, duplications, splices of two
//! inputs. Counts are fixed (seeded, so a failure reproduces); raise them with
//! `FOADRC_FUZZ_SCALE=10` for a longer run. A panic is caught, and the input is printed.

use foadrc::analysis::frequency::{Grid, Object};
use foadrc::analysis::simulate::Disturbance;
use foadrc::math::symbolic::SymPoly;
use foadrc::model::Plant;
use foadrc::sweep::{Axis, Param, SweepSpec, UncertaintyBox};
use foadrc::{CharPoly, Controller, Order};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::panic::{catch_unwind, AssertUnwindSafe};

fn scale() -> usize {
    std::env::var("FOADRC_FUZZ_SCALE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1)
}

const ALPHABET: &[&str] = &[
    "s",
    "^",
    "*",
    "/",
    "+",
    "-",
    "(",
    ")",
    ".",
    "0",
    "1",
    "2",
    "5",
    "9",
    " ",
    "e",
    "E",
    "mu",
    "a0",
    "b0",
    "K",
    "x",
    "=",
    ":",
    ",",
    "[",
    "]",
    "\"",
    "\n",
    "é",
    "\u{0}",
    "∞",
    "1e308",
    "99999999999",
    "lin",
    "log",
    "inf",
    "nan",
    "#",
];

fn random_number(rng: &mut StdRng) -> String {
    match rng.gen_range(0..6) {
        0 => rng.gen_range(0..100).to_string(),
        1 => format!("{:.3}", rng.gen_range(0.0..100.0)),
        2 => format!("{}e{}", rng.gen_range(1..10), rng.gen_range(-30..30)),
        3 => format!(".{}", rng.gen_range(0..1000)),
        4 => format!("{}/{}", rng.gen_range(0..20), rng.gen_range(0..20)),
        _ => rng.gen_range(0..10_000_000u64).to_string(),
    }
}

fn random_term(rng: &mut StdRng) -> String {
    let mut t = String::new();
    if rng.gen_bool(0.7) {
        t.push_str(&random_number(rng));
        if rng.gen_bool(0.7) {
            t.push('*');
        }
    }
    if rng.gen_bool(0.2) {
        t.push_str(["a0", "b0"][rng.gen_range(0..2)]);
        t.push('*');
    }
    if rng.gen_bool(0.8) {
        t.push('s');
        if rng.gen_bool(0.8) {
            t.push('^');
            match rng.gen_range(0..4) {
                0 => t.push_str("mu"),
                1 => t.push_str(&format!("({})", random_number(rng))),
                _ => t.push_str(&random_number(rng)),
            }
        }
    }
    if t.is_empty() || t.ends_with('*') {
        t.push('1');
    }
    t
}

fn random_sum(rng: &mut StdRng) -> String {
    let n = rng.gen_range(1..6);
    let mut out = String::new();
    for i in 0..n {
        if i > 0 || rng.gen_bool(0.2) {
            out.push_str([" + ", " - ", "+", "-"][rng.gen_range(0..4)]);
        }
        out.push_str(&random_term(rng));
    }
    out
}

fn random_plant(rng: &mut StdRng) -> String {
    match rng.gen_range(0..3) {
        0 => format!("{}/({})", random_term(rng), random_sum(rng)),
        1 => format!("({})/({})", random_sum(rng), random_sum(rng)),
        _ => random_sum(rng),
    }
}

/// Mutate `text` a few times (byte-level, on char boundaries where it matters).
fn mutate(rng: &mut StdRng, text: &str, other: &str) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for _ in 0..rng.gen_range(1..5) {
        let at = rng.gen_range(0..=s.len());
        match rng.gen_range(0..6) {
            0 => {
                let piece = ALPHABET[rng.gen_range(0..ALPHABET.len())];
                for (k, c) in piece.chars().enumerate() {
                    s.insert(at + k, c);
                }
            }
            1 if !s.is_empty() => {
                s.remove(at.min(s.len() - 1));
            }
            2 if !s.is_empty() => {
                let i = at.min(s.len() - 1);
                s[i] = ALPHABET[rng.gen_range(0..ALPHABET.len())]
                    .chars()
                    .next()
                    .unwrap();
            }
            3 => s.truncate(at),
            4 if !s.is_empty() && s.len() < 500 => {
                let (a, b) = (rng.gen_range(0..s.len()), rng.gen_range(0..s.len()));
                let (a, b) = (a.min(b), a.max(b));
                let piece: Vec<char> = s[a..b].to_vec();
                for (k, c) in piece.into_iter().enumerate() {
                    s.insert(at.min(s.len()) + k, c);
                }
            }
            _ => {
                let o: Vec<char> = other.chars().collect();
                let cut = rng.gen_range(0..=o.len());
                s.truncate(at);
                s.extend_from_slice(&o[cut..]);
            }
        }
    }
    s.into_iter().collect()
}

/// Run `f` on `n` inputs from `gen`; panics are caught and reported with the input.
fn fuzz(
    name: &str,
    n: usize,
    seed: u64,
    mut gen: impl FnMut(&mut StdRng) -> String,
    f: impl Fn(&str),
) {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut panics = Vec::new();
    for _ in 0..n {
        let input = gen(&mut rng);
        if catch_unwind(AssertUnwindSafe(|| f(&input))).is_err() {
            panics.push(input);
        }
    }
    eprintln!("fuzz {name}: {n} inputs, {} panics", panics.len());
    assert!(
        panics.is_empty(),
        "{name}: panics on {:?}",
        &panics[..panics.len().min(5)]
    );
}

const PLANT_SEEDS: &[&str] = &[
    "b0/(s^mu + a0)",
    "1/(14994*s^1.31 + 6009.5*s^0.97 + 1.69)",
    "(2*s^0.5 + 1)/(s^1.5 + 3*s^0.5 + 4)",
    "3/(0.8*s^2.2 + 0.5*s^0.9 + 1)",
    "1/(s^(3/2) + 2s^1/2 + 1)",
];

#[test]
fn the_plant_parser_never_panics_and_names_the_column() {
    let n = 2_000_000 * scale();
    let mut pick = 0usize;
    fuzz(
        "plant",
        n,
        1,
        |rng| {
            pick += 1;
            if pick % 3 == 0 {
                random_plant(rng)
            } else {
                let a = PLANT_SEEDS[rng.gen_range(0..PLANT_SEEDS.len())];
                let b = if rng.gen_bool(0.5) {
                    random_plant(rng)
                } else {
                    PLANT_SEEDS[rng.gen_range(0..PLANT_SEEDS.len())].to_string()
                };
                mutate(rng, a, &b)
            }
        },
        |text| match Plant::parse(text) {
            Ok(p) => {
                assert!(p.numerator.len() <= 40 && p.denominator.len() <= 40);
                assert!(p
                    .numerator
                    .iter()
                    .chain(&p.denominator)
                    .all(|t| t.coefficient.is_finite() && t.coefficient != 0.0));
            }
            Err(e) => {
                let m = e.to_string();
                assert!(
                    m.contains("plant") && m.contains("column "),
                    "{text:?}: {m}"
                );
            }
        },
    );
}

#[test]
fn accepted_plants_derive_or_fail_cleanly() {
    // Every plant the parser accepts goes through the derivation: an error (q too large, degree
    // too high), never a panic.
    let order = Order::parse("0.8").unwrap();
    let n = 10_000 * scale();
    let mut rng = StdRng::seed_from_u64(2);
    let mut derived = 0;
    for _ in 0..n {
        let text = random_plant(&mut rng);
        let Ok(plant) = Plant::parse(&text) else {
            continue;
        };
        let r = catch_unwind(AssertUnwindSafe(|| {
            CharPoly::with_plant(Controller::Ifadrc, order, &plant, 100)
                .map(|cp| cp.nominal_degree())
        }));
        match r {
            Ok(Ok(_)) => derived += 1,
            Ok(Err(e)) => assert!(e.to_string().contains("plant"), "{text}: {e}"),
            Err(_) => panic!("derivation panicked on {text:?}"),
        }
    }
    eprintln!("fuzz derive: {n} generated plants, {derived} derived");
    assert!(
        derived > n / 20,
        "too few accepted plants ({derived}): the generator is off"
    );
}

#[test]
fn the_other_parsers_never_panic() {
    let n = 300_000 * scale();
    let orders = ["0.8", "4/5", ".75", "8e-1", "1.99", "0.000001"];
    fuzz(
        "order",
        n,
        3,
        |rng| {
            let seed = orders[rng.gen_range(0..orders.len())];
            mutate(rng, seed, "1/3")
        },
        |t| {
            let _ = Order::parse(t);
            let _ = Order::parse_with_bound(t, 7);
        },
    );
    let polys = ["(a0 + b)^2 - 2*a0*b", "s^2*r*b + s*K*beta1", "b0*beta2*K"];
    fuzz(
        "symbolic",
        n,
        4,
        |rng| {
            let seed = polys[rng.gen_range(0..polys.len())];
            mutate(rng, seed, "(s^9)^9")
        },
        |t| {
            let _ = SymPoly::parse(t);
        },
    );
    let axes = [
        "K=lin:1:1000:500",
        "omega_o=log:1:1e4:50",
        "b=1,2,5",
        "delay=0,1e-3",
    ];
    fuzz(
        "axis",
        n,
        5,
        |rng| {
            let seed = axes[rng.gen_range(0..axes.len())];
            mutate(rng, seed, "mu=log:0.1:0.9:99999999")
        },
        |t| {
            let _ = Axis::parse(t);
        },
    );
    let grids = ["1e-1:1e5:400", "1,10,100", "0.5:2:3"];
    fuzz(
        "grid",
        n,
        6,
        |rng| {
            let seed = grids[rng.gen_range(0..grids.len())];
            mutate(rng, seed, "1:2:99999999999")
        },
        |t| {
            let _ = Grid::parse(t);
        },
    );
    let boxes = ["b0=0.5:2", "a0=-10:10", "mu=0.7:0.9"];
    fuzz(
        "uncertainty",
        n,
        7,
        |rng| {
            let seed = boxes[rng.gen_range(0..boxes.len())];
            mutate(rng, seed, "K=1:2")
        },
        |t| {
            let _ = UncertaintyBox::parse(&[t.to_string()], 3);
        },
    );
    let disturbances = ["none", "step:0.05:1", "sine:0.5:100"];
    fuzz(
        "disturbance",
        n,
        8,
        |rng| {
            // Never a file: mutations must not read the disk.
            {
                let seed = disturbances[rng.gen_range(0..disturbances.len())];
                mutate(rng, seed, "step:1:1")
            }
            .replace("file", "fyle")
        },
        |t| {
            let _ = Disturbance::parse(t);
        },
    );
    let words = [
        "plant",
        "closed-loop",
        "observer-z1-y",
        "iadrc",
        "omega_o",
        "K",
    ];
    fuzz(
        "names",
        n,
        9,
        |rng| {
            let seed = words[rng.gen_range(0..words.len())];
            mutate(rng, seed, "observer-q_hat-u")
        },
        |t| {
            let _ = t.parse::<Object>();
            let _ = t.parse::<Controller>();
            let _ = t.parse::<Param>();
        },
    );
}

#[test]
fn spec_files_never_panic() {
    let seeds = [
        "controllers = [\"ifadrc\"]\n[base]\nmu = 0.8\nplant = \"1/(s^0.9 + a0)\"\ndelay = 1e-4\n[[axis]]\nparam = \"K\"\nlog = [1.0, 1000.0, 5]\n",
        "outputs = [\"verdict\", \"margin\"]\nchunk_size = 16\n[[axis]]\nparam = \"omega_o\"\nvalues = [10.0, 100.0]\n",
        "[base]\nK = 150.0\nomega_o = 400.0\n[[axis]]\nparam = \"delay\"\nlin = [0.0, 0.001, 3]\n",
    ];
    let n = 50_000 * scale();
    fuzz(
        "spec",
        n,
        10,
        |rng| {
            let a = seeds[rng.gen_range(0..seeds.len())];
            let b = seeds[rng.gen_range(0..seeds.len())];
            mutate(rng, a, b)
        },
        |t| {
            if let Err(e) = SweepSpec::from_toml(t, "fuzz.toml") {
                assert!(e.to_string().contains("fuzz.toml"), "{e}");
            }
        },
    );
}
