//! The position controller of Fig. 6: three independent sub-controllers for x, y and z, each
//! taking its axis' position error `e = p* - p` (eq. 21) and error rate `de = v* - v`, and
//! returning that axis' desired velocity for the geometric velocity controller.
use nalgebra::Vector3;

use super::axis::AxisController;
use super::source::{SourceError, VelocitySource};
use super::VelocityCommand;
use crate::reference::Reference;
use crate::uav::State;

/// Three axis controllers tracking a [`Reference`], at a fixed desired yaw.
#[derive(Debug, Clone)]
pub struct PositionController<C> {
    axes: [C; 3],
    reference: Reference,
    yaw: f64,
}

impl<C: AxisController> PositionController<C> {
    /// Axes x, y, z in this order; `yaw` \[rad\] is held throughout.
    pub fn new(axes: [C; 3], reference: Reference, yaw: f64) -> Self {
        PositionController {
            axes,
            reference,
            yaw,
        }
    }

    /// The reference tracked.
    pub fn reference(&self) -> &Reference {
        &self.reference
    }
}

impl<C: AxisController> VelocitySource for PositionController<C> {
    fn desired_velocity(
        &mut self,
        t: f64,
        dt: f64,
        state: &State,
    ) -> Result<VelocityCommand, SourceError> {
        let (p_ref, v_ref) = self.reference.sample(t);
        let e = p_ref - state.position;
        let de = v_ref - state.velocity;
        let mut v = Vector3::zeros();
        for (i, axis) in self.axes.iter_mut().enumerate() {
            v[i] = axis.step(e[i], de[i], dt);
        }
        Ok(VelocityCommand::new(v, self.yaw))
    }

    fn reset(&mut self) {
        for a in &mut self.axes {
            a.reset();
        }
    }
}
