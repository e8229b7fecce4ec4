"""CeDiRNet-6DoF training side (SPEC §2): model, targets and losses, data loaders,
the synthetic hanging-cloth generator, training commands, evaluation and ONNX export
of the models the Rust cell runs."""
