"""The render stages: plan (pre-flight), load, W stage, blend, and the local and distributed runners."""
