//! Any controller run on the state estimate instead of the observation's base state.

use argos_kin::{JointCommand, Observation, RobotModel};

use super::{BaseEstimate, EstimatorParams, StateEstimator};
use crate::{Controller, CtrlError, FaultCounts, Telemetry};

/// A [`Controller`] behind a [`StateEstimator`]: every observation's base pose and twist are
/// replaced by the estimate from its IMU sample, joint encoders and contact switches before the
/// inner controller sees it. The inner controller never sees the base state it was given.
pub struct EstimatedController {
    estimator: StateEstimator,
    inner: Box<dyn Controller + Send>,
}

impl EstimatedController {
    /// `inner` run on the estimate of an estimator for `model` with `params`.
    pub fn new(
        model: &RobotModel,
        params: EstimatorParams,
        inner: Box<dyn Controller + Send>,
    ) -> Result<Self, CtrlError> {
        Ok(EstimatedController {
            estimator: StateEstimator::new(model, params)?,
            inner,
        })
    }

    /// The estimator.
    pub fn estimator(&self) -> &StateEstimator {
        &self.estimator
    }

    /// The inner controller.
    pub fn inner(&self) -> &dyn Controller {
        self.inner.as_ref()
    }
}

impl Controller for EstimatedController {
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn reset(&mut self, obs: &Observation) -> Result<(), CtrlError> {
        self.estimator.reset(obs)?;
        self.inner.reset(&self.estimator.apply(obs))
    }

    fn update(&mut self, t: f64, obs: &Observation) -> Result<JointCommand, CtrlError> {
        self.estimator.update(obs)?;
        self.inner.update(t, &self.estimator.apply(obs))
    }

    fn telemetry(&self) -> Option<&Telemetry> {
        self.inner.telemetry()
    }

    fn faults(&self) -> FaultCounts {
        self.inner.faults()
    }

    fn estimate(&self) -> Option<&BaseEstimate> {
        Some(self.estimator.estimate())
    }

    fn prediction(&self) -> Option<&crate::Prediction> {
        self.inner.prediction()
    }
}
