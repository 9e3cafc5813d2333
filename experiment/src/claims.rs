//! The paper's five claims, each tested with a non-parametric test and Holm's correction over the
//! claim's family of comparisons (α = 0.05).
//!
//! 1. On its training terrain CMA-ES beats QD, on every terrain (Mann–Whitney, CMA-ES > QD).
//! 2. After transfer CMA-ES loses more fitness than QD on most terrain pairs (Mann–Whitney on the
//!    gains, QD > CMA-ES, significant in more than half of the pairs).
//! 3. QD archives gain when moved to flat, from every other terrain (Wilcoxon, paired by trial).
//! 4. CMA-ES gaits trained on valley gain on (every) other terrain (Wilcoxon).
//! 5. QD archives trained on spiky drop only on valley (Wilcoxon: a significant loss on valley and
//!    on no other terrain).
//!
//! "QD" is MAP-Elites, the paper's QDA.

use serde::Serialize;

use crate::config::Algorithm;
use crate::protocol::RunRecord;
use crate::stats::{holm, mann_whitney_u, wilcoxon_signed_rank, Alternative, TestResult};

/// Significance level of every claim.
pub const ALPHA: f64 = 0.05;

/// One comparison inside a claim.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// What is compared, e.g. "spiky → flat".
    pub label: String,
    /// Mean of the first sample (m/s).
    pub mean_a: f64,
    /// Mean of the second sample (m/s).
    pub mean_b: f64,
    /// The test, or `None` when it could not be computed (e.g. all differences zero).
    pub test: Option<TestResult>,
    /// Holm-adjusted p-value.
    pub p_holm: f64,
    /// Whether this comparison supports the claim.
    pub supports: bool,
}

/// The verdict on one claim.
#[derive(Debug, Clone, Serialize)]
pub struct ClaimResult {
    /// Claim number (1–5).
    pub number: usize,
    /// The claim in the paper's words.
    pub statement: String,
    /// The test used, in words.
    pub method: String,
    /// The comparisons.
    pub comparisons: Vec<Comparison>,
    /// `Some(true)` reproduced, `Some(false)` not reproduced, `None` not testable with this config.
    pub reproduced: Option<bool>,
    /// Why, in one sentence.
    pub summary: String,
}

/// Per-trial fitness tables extracted from the records.
pub struct Tables<'a> {
    records: &'a [RunRecord],
    terrains: Vec<String>,
}

impl<'a> Tables<'a> {
    /// Tables over `terrains` (config order).
    pub fn new(records: &'a [RunRecord], terrains: &[String]) -> Self {
        Tables {
            records,
            terrains: terrains.to_vec(),
        }
    }

    fn runs(&self, alg: Algorithm, train: usize) -> Vec<&RunRecord> {
        let mut v: Vec<&RunRecord> = self
            .records
            .iter()
            .filter(|r| r.spec.algorithm == alg && r.spec.terrain == train)
            .collect();
        v.sort_by_key(|r| r.spec.trial);
        v
    }

    /// Training fitness of every trial.
    pub fn train(&self, alg: Algorithm, train: usize) -> Vec<f64> {
        self.runs(alg, train)
            .iter()
            .map(|r| r.train_fitness)
            .collect()
    }

    /// Fitness on `test` of every trial (the training fitness when `test == train`).
    pub fn test(&self, alg: Algorithm, train: usize, test: usize) -> Vec<f64> {
        if test == train {
            return self.train(alg, train);
        }
        let name = &self.terrains[test];
        self.runs(alg, train)
            .iter()
            .filter_map(|r| {
                r.transfers
                    .iter()
                    .find(|t| &t.terrain == name)
                    .map(|t| t.fitness)
            })
            .collect()
    }

    /// Gain (test − train) of every trial.
    pub fn gain(&self, alg: Algorithm, train: usize, test: usize) -> Vec<f64> {
        self.train(alg, train)
            .iter()
            .zip(self.test(alg, train, test))
            .map(|(a, b)| b - a)
            .collect()
    }

    fn index(&self, name: &str) -> Option<usize> {
        self.terrains
            .iter()
            .position(|t| t == name || (name == "sparsespike" && t == "sawtooth"))
    }
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// Fill in Holm-adjusted p-values and the `supports` flag (significant in the tested direction).
fn finish(mut cs: Vec<Comparison>) -> Vec<Comparison> {
    let raw: Vec<f64> = cs
        .iter()
        .map(|c| c.test.map_or(1.0, |t| t.p_value))
        .collect();
    for (c, p) in cs.iter_mut().zip(holm(&raw)) {
        c.p_holm = p;
        c.supports = c.test.is_some() && p < ALPHA;
    }
    cs
}

fn comparison(label: String, a: &[f64], b: &[f64], test: Option<TestResult>) -> Comparison {
    Comparison {
        label,
        mean_a: mean(a),
        mean_b: mean(b),
        test,
        p_holm: 1.0,
        supports: false,
    }
}

fn untestable(number: usize, statement: &str, method: &str, why: &str) -> ClaimResult {
    ClaimResult {
        number,
        statement: statement.into(),
        method: method.into(),
        comparisons: vec![],
        reproduced: None,
        summary: format!("not testable with this configuration: {why}"),
    }
}

/// Test all five claims.
pub fn evaluate_claims(t: &Tables) -> Vec<ClaimResult> {
    vec![claim1(t), claim2(t), claim3(t), claim4(t), claim5(t)]
}

const QD: Algorithm = Algorithm::MapElites;
const CMA: Algorithm = Algorithm::CmaEs;

fn has_both(t: &Tables) -> bool {
    t.records.iter().any(|r| r.spec.algorithm == QD)
        && t.records.iter().any(|r| r.spec.algorithm == CMA)
}

fn claim1(t: &Tables) -> ClaimResult {
    let st = "On its training terrain CMA-ES beats QD, on every terrain.";
    let me = "Mann–Whitney U, one-sided (CMA-ES > QD) on training-terrain max fitness, per terrain; Holm over terrains.";
    if !has_both(t) {
        return untestable(1, st, me, "needs both map-elites and cma-es");
    }
    let cs = finish(
        (0..t.terrains.len())
            .map(|i| {
                let (a, b) = (t.train(CMA, i), t.train(QD, i));
                let test = mann_whitney_u(&a, &b, Alternative::Greater);
                comparison(t.terrains[i].clone(), &a, &b, test)
            })
            .collect(),
    );
    let k = cs.iter().filter(|c| c.supports).count();
    ClaimResult {
        number: 1,
        statement: st.into(),
        method: me.into(),
        reproduced: Some(k == cs.len()),
        summary: format!(
            "CMA-ES significantly better on {k} of {} terrains",
            cs.len()
        ),
        comparisons: cs,
    }
}

fn claim2(t: &Tables) -> ClaimResult {
    let st = "After transfer CMA-ES loses more fitness than QD on most terrain pairs.";
    let me = "Mann–Whitney U, one-sided (QD gain > CMA-ES gain; gain = test − training fitness) per training → test pair; Holm over pairs; reproduced when significant in more than half.";
    if !has_both(t) {
        return untestable(2, st, me, "needs both map-elites and cma-es");
    }
    if t.terrains.len() < 2 {
        return untestable(2, st, me, "needs at least two terrains");
    }
    let mut cs = Vec::new();
    for i in 0..t.terrains.len() {
        for j in 0..t.terrains.len() {
            if i == j {
                continue;
            }
            let (a, b) = (t.gain(QD, i, j), t.gain(CMA, i, j));
            let test = mann_whitney_u(&a, &b, Alternative::Greater);
            cs.push(comparison(
                format!("{} → {}", t.terrains[i], t.terrains[j]),
                &a,
                &b,
                test,
            ));
        }
    }
    let cs = finish(cs);
    let k = cs.iter().filter(|c| c.supports).count();
    ClaimResult {
        number: 2,
        statement: st.into(),
        method: me.into(),
        reproduced: Some(2 * k > cs.len()),
        summary: format!("QD loses significantly less on {k} of {} pairs", cs.len()),
        comparisons: cs,
    }
}

/// Paired gains of `alg` trained on `train`, tested against every terrain in `tests`.
fn paired(
    t: &Tables,
    alg: Algorithm,
    train: usize,
    tests: &[usize],
    alt: Alternative,
) -> Vec<Comparison> {
    tests
        .iter()
        .map(|&j| {
            let (after, before) = (t.test(alg, train, j), t.train(alg, train));
            let test = wilcoxon_signed_rank(&after, &before, alt);
            comparison(
                format!("{} → {}", t.terrains[train], t.terrains[j]),
                &after,
                &before,
                test,
            )
        })
        .collect()
}

fn claim3(t: &Tables) -> ClaimResult {
    let st = "QD archives gain when moved to flat from every other terrain.";
    let me = "Wilcoxon signed-rank, one-sided (fitness on flat > training fitness), paired by trial, per training terrain; Holm over terrains.";
    let Some(flat) = t.index("flat") else {
        return untestable(3, st, me, "flat is not among the terrains");
    };
    if !t.records.iter().any(|r| r.spec.algorithm == QD) || t.terrains.len() < 2 {
        return untestable(3, st, me, "needs map-elites and a terrain besides flat");
    }
    let cs: Vec<Comparison> = (0..t.terrains.len())
        .filter(|&i| i != flat)
        .flat_map(|i| paired(t, QD, i, &[flat], Alternative::Greater))
        .collect();
    let cs = finish(cs);
    let k = cs.iter().filter(|c| c.supports).count();
    ClaimResult {
        number: 3,
        statement: st.into(),
        method: me.into(),
        reproduced: Some(k == cs.len()),
        summary: format!("significant gain on flat from {k} of {} terrains", cs.len()),
        comparisons: cs,
    }
}

fn claim4(t: &Tables) -> ClaimResult {
    let st = "CMA-ES gaits trained on valley gain on other terrains.";
    let me = "Wilcoxon signed-rank, one-sided (test fitness > training fitness), paired by trial, valley → each other terrain; Holm over test terrains; reproduced when all gain.";
    let Some(valley) = t.index("valley") else {
        return untestable(4, st, me, "valley is not among the terrains");
    };
    if !t.records.iter().any(|r| r.spec.algorithm == CMA) || t.terrains.len() < 2 {
        return untestable(4, st, me, "needs cma-es and a terrain besides valley");
    }
    let tests: Vec<usize> = (0..t.terrains.len()).filter(|&j| j != valley).collect();
    let cs = finish(paired(t, CMA, valley, &tests, Alternative::Greater));
    let k = cs.iter().filter(|c| c.supports).count();
    ClaimResult {
        number: 4,
        statement: st.into(),
        method: me.into(),
        reproduced: Some(k == cs.len()),
        summary: format!("significant gain on {k} of {} other terrains", cs.len()),
        comparisons: cs,
    }
}

fn claim5(t: &Tables) -> ClaimResult {
    let st = "QD archives trained on spiky drop in fitness only on valley.";
    let me = "Wilcoxon signed-rank, one-sided (test fitness < training fitness), paired by trial, spiky → each other terrain; Holm over test terrains; reproduced when the loss is significant on valley and on no other terrain.";
    let (Some(spiky), Some(valley)) = (t.index("spiky"), t.index("valley")) else {
        return untestable(5, st, me, "needs spiky and valley among the terrains");
    };
    if !t.records.iter().any(|r| r.spec.algorithm == QD) {
        return untestable(5, st, me, "needs map-elites");
    }
    let tests: Vec<usize> = (0..t.terrains.len()).filter(|&j| j != spiky).collect();
    let mut cs = finish(paired(t, QD, spiky, &tests, Alternative::Less));
    let label_valley = format!("{} → {}", t.terrains[spiky], t.terrains[valley]);
    let drops: Vec<String> = cs
        .iter()
        .filter(|c| c.supports)
        .map(|c| c.label.clone())
        .collect();
    let valley_drops = drops.contains(&label_valley);
    let others = drops.iter().filter(|l| **l != label_valley).count();
    // Here a comparison "supports" the claim when its verdict matches the claim's expectation.
    for c in cs.iter_mut() {
        c.supports = if c.label == label_valley {
            c.supports
        } else {
            !c.supports
        };
    }
    ClaimResult {
        number: 5,
        statement: st.into(),
        method: me.into(),
        reproduced: Some(valley_drops && others == 0),
        summary: format!(
            "significant loss on valley: {}; on other terrains: {others} of {}",
            if valley_drops { "yes" } else { "no" },
            tests.len() - 1
        ),
        comparisons: cs,
    }
}
