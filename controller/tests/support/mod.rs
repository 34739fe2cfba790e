//! What the controller's integration tests share.
use quad_controller::{
    ControllerConfig, DerivativeSource, DifferentiatorConfig, EstimatorConfig, Linearization,
    SensorNoise,
};

/// The paper's configuration (Table I, Eq. (11)) under both linearizations, with each derivative
/// source: the model, Levant's differentiators, and the estimator on RotorPy's stated sensor
/// noise (its disturbance density from a bound of 20 m/s⁴ on |d̈|, (E10), as the design rule's).
pub fn paper_configs() -> Vec<ControllerConfig> {
    let mut all = Vec::new();
    for lin in [Linearization::Feedback, Linearization::Feedforward] {
        let paper = ControllerConfig::paper(lin);
        let estimator = EstimatorConfig {
            sensors: SensorNoise::ROTORPY,
            disturbance_density: quad_controller::estimator::disturbance_density(
                &SensorNoise::ROTORPY,
                20.0,
                paper.sample_time,
                paper.nominal.gravity,
            )
            .expect("a positive bound"),
            motor_time_constant: 0.0,
            initial_disturbance: paper.nominal.gravity,
        };
        for source in [
            DerivativeSource::Model,
            DerivativeSource::Differentiator(DifferentiatorConfig::PAPER),
            DerivativeSource::Estimator(estimator),
        ] {
            let mut c = paper;
            c.derivative_source = source;
            all.push(c);
        }
    }
    all
}
