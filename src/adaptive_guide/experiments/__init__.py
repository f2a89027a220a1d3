"""The paper's experiments in simulation (Sec. III-B validation study, Sec. III-C proof of
concept): the in-process lane (:mod:`lane`), the batch runner, statistics, figures and the
report. docs/experiments.md describes them."""
