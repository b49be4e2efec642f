# SPDX-License-Identifier: Apache-2.0
"""Writes a trained EdgeCnn as the library's weights file (docs/weights-format.md)."""

from . import safetensors_io as st
from .edge_cnn import EdgeCnn


def metadata(model: EdgeCnn, alpha=None, census_window=None, temperature=None, extra=None):
    c = model.cfg
    meta = {"format": "opencv_dt.edge_cnn", "format_version": "1",
            "architecture": c.architecture, "mean": ",".join(st.fmt(m) for m in c.mean),
            "channel_order": c.channel_order, "input_scale": st.fmt(c.input_scale),
            "sigma": st.fmt(c.sigma)}
    if c.prior:
        meta["prior"] = c.prior
        meta["prior_sigma_spatial"] = st.fmt(c.prior_sigma_spatial)
        meta["prior_sigma_color"] = st.fmt(c.prior_sigma_color)
    if alpha is not None:
        meta["alpha"] = st.fmt(alpha)
    if census_window is not None:
        meta["census_window"] = str(int(census_window))
    if temperature is not None:
        meta["temperature"] = st.fmt(temperature)
    meta.update({k: str(v) for k, v in (extra or {}).items()})
    return meta


def export_model(path, model: EdgeCnn, **kw):
    tensors = {k: v.detach().to("cpu").float().numpy() for k, v in model.state_dict().items()}
    st.write(path, tensors, metadata(model, **kw))


def load_model(path) -> EdgeCnn:
    """A weights file back into an EdgeCnn (stages, layers and widths read from the tensors)."""
    import torch
    from .edge_cnn import CnnConfig
    tensors, meta = st.read(path)
    layers, widths = [], []
    s = 1
    while f"stage{s}.conv1.weight" in tensors:
        n = 1
        while f"stage{s}.conv{n + 1}.weight" in tensors:
            n += 1
        layers.append(n)
        widths.append(tensors[f"stage{s}.conv{n}.weight"].shape[0])
        s += 1
    cfg = CnnConfig(layers=layers, widths=widths,
                    mean=[float(v) for v in meta["mean"].split(",")],
                    channel_order=meta["channel_order"], input_scale=float(meta["input_scale"]),
                    sigma=float(meta["sigma"]), architecture=meta["architecture"],
                    prior=meta.get("prior", ""),
                    prior_sigma_spatial=float(meta.get("prior_sigma_spatial", 60.0)),
                    prior_sigma_color=float(meta.get("prior_sigma_color", 60.0)))
    model = EdgeCnn(cfg)
    model.load_state_dict({k: torch.from_numpy(v.astype("float32")) for k, v in tensors.items()})
    return model, meta
