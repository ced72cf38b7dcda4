//! Seeded kinematic scenarios with ground truth and sensor models, written in the dataset layout.
