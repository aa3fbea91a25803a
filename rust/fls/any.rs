//! A TSK or a Mamdani system behind one type: what a fuzzy PID flies
//! ([`crate::control::SystemMap`]) and what Python holds, so that a caller asks either kind
//! the same questions.
use std::sync::Arc;

use super::system::Outputs;
use super::{FlsError, Input, Mamdani, Reducer, TNorm, Tsk};

/// A shared TSK or Mamdani system. Equal when the systems are.
#[derive(Debug, Clone, PartialEq)]
pub enum AnySystem {
    /// A TSK system.
    Tsk(Arc<Tsk>),
    /// A Mamdani system.
    Mamdani(Arc<Mamdani>),
}

impl From<Arc<Tsk>> for AnySystem {
    fn from(t: Arc<Tsk>) -> Self {
        AnySystem::Tsk(t)
    }
}

impl From<Arc<Mamdani>> for AnySystem {
    fn from(m: Arc<Mamdani>) -> Self {
        AnySystem::Mamdani(m)
    }
}

impl AnySystem {
    /// The inputs, in order.
    pub fn inputs(&self) -> &[Input] {
        match self {
            AnySystem::Tsk(t) => t.inputs(),
            AnySystem::Mamdani(m) => m.inputs(),
        }
    }

    /// The output names, in order.
    pub fn output_names(&self) -> Vec<&str> {
        match self {
            AnySystem::Tsk(t) => t.outputs().iter().map(String::as_str).collect(),
            AnySystem::Mamdani(m) => m.outputs().iter().map(|o| o.name.as_str()).collect(),
        }
    }

    /// Number of rules.
    pub fn n_rules(&self) -> usize {
        match self {
            AnySystem::Tsk(t) => t.rules().len(),
            AnySystem::Mamdani(m) => m.rules().len(),
        }
    }

    /// The default reducer.
    pub fn reducer(&self) -> Reducer {
        match self {
            AnySystem::Tsk(t) => t.reducer(),
            AnySystem::Mamdani(m) => m.reducer(),
        }
    }

    /// The t-norm.
    pub fn t_norm(&self) -> TNorm {
        match self {
            AnySystem::Tsk(t) => t.t_norm(),
            AnySystem::Mamdani(m) => m.t_norm(),
        }
    }

    /// The rules as text, in order.
    pub fn rule_texts(&self) -> Vec<String> {
        match self {
            AnySystem::Tsk(t) => t.rule_texts(),
            AnySystem::Mamdani(m) => m.rule_texts(),
        }
    }

    /// Work units of one point, what a split of points over threads weighs them by: the
    /// rules (times the samples of a Mamdani centroid).
    pub fn work_per_point(&self) -> usize {
        match self {
            AnySystem::Tsk(t) => t.rules().len(),
            AnySystem::Mamdani(m) => m.work_per_point(),
        }
    }

    /// [`Tsk::evaluate_into`] or [`Mamdani::evaluate_into`].
    pub fn evaluate_into(
        &self,
        xs: &[f64],
        reducer: Reducer,
        out: Outputs<'_>,
        stop: &dyn Fn() -> bool,
    ) -> Result<(), FlsError> {
        match self {
            AnySystem::Tsk(t) => t.evaluate_into(xs, reducer, out, stop),
            AnySystem::Mamdani(m) => m.evaluate_into(xs, reducer, out, stop),
        }
    }

    /// The firing intervals of every rule at each point of `xs` (row-major, one value per
    /// input), appended to `out` as `lower, upper` pairs, rule by rule, point by point.
    pub fn firing_all(&self, xs: &[f64], out: &mut Vec<f64>) {
        match self {
            AnySystem::Tsk(t) => {
                let mut ws = t.workspace();
                self.each_firing(xs, out, |p, b| t.firing_into(p, &mut ws, b));
            }
            AnySystem::Mamdani(m) => {
                let mut ws = m.workspace();
                self.each_firing(xs, out, |p, b| m.firing_into(p, &mut ws, b));
            }
        }
    }

    fn each_firing(
        &self,
        xs: &[f64],
        out: &mut Vec<f64>,
        mut fire: impl FnMut(&[f64], &mut [(f64, f64)]),
    ) {
        let mut buf = vec![(0.0, 0.0); self.n_rules()];
        for p in xs.chunks_exact(self.inputs().len().max(1)) {
            fire(p, &mut buf);
            out.extend(buf.iter().flat_map(|&(l, u)| [l, u]));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fls::It2Set;

    fn tsk() -> Tsk {
        let sets = |n: &str| Input {
            name: n.into(),
            sets: vec![
                (
                    "N".into(),
                    It2Set::gauss_uncertain_mean(-1.0, -0.8, 0.6).unwrap(),
                ),
                (
                    "P".into(),
                    It2Set::gauss_uncertain_sigma(1.0, 0.4, 0.7).unwrap(),
                ),
            ],
        };
        let rules = [
            "if a is N and b is N then y = -1",
            "if a is P or b is P then y = 0.5 a + 2",
        ];
        Tsk::from_text(
            vec![sets("a"), sets("b")],
            &rules,
            TNorm::Product,
            Reducer::Exact,
        )
        .unwrap()
    }

    fn mamdani() -> Mamdani {
        let t = tsk();
        let out = crate::fls::Output {
            name: "u".into(),
            domain: (-2.0, 2.0),
            sets: vec![
                (
                    "L".into(),
                    It2Set::gauss_uncertain_mean(-1.0, -0.5, 0.5).unwrap(),
                ),
                (
                    "H".into(),
                    It2Set::gauss_uncertain_sigma(1.0, 0.3, 0.6).unwrap(),
                ),
            ],
        };
        let rules = ["if a is N then u is L", "if b is P then u is H"];
        let (method, red) = (crate::fls::Method::Centroid, Reducer::Exact);
        Mamdani::from_text(
            t.inputs().to_vec(),
            vec![out],
            &rules,
            TNorm::Min,
            red,
            method,
            101,
        )
        .unwrap()
    }

    #[test]
    fn a_mamdani_system_answers_as_itself() {
        let m = mamdani();
        let any = AnySystem::from(Arc::new(m.clone()));
        assert_eq!(any.output_names(), ["u"]);
        assert_eq!((any.n_rules(), any.work_per_point()), (2, 2 * 101));
        assert_eq!(
            (any.t_norm(), any.rule_texts()),
            (TNorm::Min, m.rule_texts())
        );
        let xs = [-0.9, 0.3, 0.7, 1.2];
        let mut fire = Vec::new();
        any.firing_all(&xs, &mut fire);
        let (mut ws, mut one) = (m.workspace(), [(0.0, 0.0); 2]);
        m.firing_into(&xs[2..], &mut ws, &mut one);
        assert_eq!(fire[4..], [one[0].0, one[0].1, one[1].0, one[1].1]);
        let (mut l, mut r, mut y) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        let out = Outputs {
            y_l: &mut l,
            y_r: &mut r,
            y: &mut y,
        };
        any.evaluate_into(&xs, Reducer::Km, out, &|| false).unwrap();
        let want = m.evaluate(&xs[2..], Reducer::Km).unwrap()[0];
        assert_eq!((l[1], r[1], y[1]), want);
    }

    #[test]
    fn either_kind_answers_as_the_system_it_holds() {
        let t = tsk();
        let any = AnySystem::from(Arc::new(t.clone()));
        assert_eq!(any.output_names(), ["y"]);
        assert_eq!((any.inputs().len(), any.n_rules()), (2, 2));
        assert_eq!(any.work_per_point(), 2);
        assert_eq!(any.rule_texts(), t.rule_texts());
        let xs = [-0.9, 0.3, 0.7, 1.2, 0.0, 0.0];
        let mut fire = Vec::new();
        any.firing_all(&xs, &mut fire);
        let mut ws = t.workspace();
        let mut one = [(0.0, 0.0); 2];
        for (p, x) in xs.chunks_exact(2).enumerate() {
            t.firing_into(x, &mut ws, &mut one);
            let pairs: Vec<f64> = one.iter().flat_map(|&(l, u)| [l, u]).collect();
            assert_eq!(fire[4 * p..4 * p + 4], pairs[..]);
        }
        let run = |s: &crate::fls::split::Serial<'_>| {
            let (mut l, mut r, mut y) = (vec![0.0; 3], vec![0.0; 3], vec![0.0; 3]);
            s(
                &xs,
                Outputs {
                    y_l: &mut l,
                    y_r: &mut r,
                    y: &mut y,
                },
                &|| false,
            )
            .unwrap();
            (l, r, y)
        };
        let red = Reducer::Km;
        assert_eq!(
            run(&|x, o, stop| any.evaluate_into(x, red, o, stop)),
            run(&|x, o, stop| t.evaluate_into(x, red, o, stop)),
        );
    }
}
