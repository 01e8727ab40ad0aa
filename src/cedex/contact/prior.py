"""The sampling prior: a Gaussian fitted to the aggregate posterior of the training maps.

With the small KL weight that keeps reconstructions sharp, the encoder's posteriors cover only
part of N(0, I); codes drawn from N(0, I) then often fall between them and decode to faint,
washed-out maps. Sampling instead from one Gaussian fitted to the posteriors of the training
maps (mean and covariance of the aggregate posterior, i.e. the covariance of the posterior
means plus the mean posterior variance; Ghosh et al. 2020, "From variational to deterministic
autoencoders", ex-post density estimation) keeps the samples where the decoder was trained.
"""

from __future__ import annotations

import torch

from .data import ObjectMaps
from .evaluate import _one_hot, object_features
from .model import ContactCVAE


@torch.no_grad()
def aggregate_posterior(model: ContactCVAE, objs: list[ObjectMaps], chunk: int = 32) -> dict[str, tuple[torch.Tensor, torch.Tensor]]:
    """Mean (Z,) and covariance (Z, Z) of the aggregate posterior of z_c and of z_p over all maps."""
    model.eval()
    out = {"c": ([], []), "p": ([], [])}
    for o in objs:
        feat = object_features(model, o)
        for s in range(0, o.n_maps, chunk):
            c = o.contact[s:s + chunk][None].to(feat.device)
            pt = _one_hot(o.part[s:s + chunk][None].to(feat.device), model.cfg.n_parts)
            for name, (mu, lv) in (("c", model.contact_encoder(feat, c)), ("p", model.part_encoder(feat, c, pt))):
                out[name][0].append(mu[0].double().cpu())
                out[name][1].append(lv[0].double().exp().cpu())
    res = {}
    for name, (mus, vars_) in out.items():
        mu, var = torch.cat(mus), torch.cat(vars_)  # (M, Z)
        mean = mu.mean(0)
        d = mu - mean
        cov = d.T @ d / max(1, mu.shape[0] - 1) + torch.diag(var.mean(0))
        res[name] = (mean, cov)
    return res


def fit_latent_prior(model: ContactCVAE, objs: list[ObjectMaps]) -> dict:
    """Replace the model's sampling prior by the aggregate posterior of ``objs``' maps; returns a
    summary (per latent: trace of the covariance, norm of the mean, smallest eigenvalue)."""
    summary = {}
    for name, (mean, cov) in aggregate_posterior(model, objs).items():
        cov = 0.5 * (cov + cov.T) + 1e-6 * torch.eye(len(mean), dtype=cov.dtype)
        chol = torch.linalg.cholesky(cov)
        getattr(model, f"prior_{name}_mean").copy_(mean.to(torch.float32))
        getattr(model, f"prior_{name}_chol").copy_(chol.to(torch.float32))
        ev = torch.linalg.eigvalsh(cov)
        summary[f"z_{name}"] = {"mean_norm": float(mean.norm()), "trace": float(cov.diagonal().sum()),
                                "min_eig": float(ev.min()), "max_eig": float(ev.max()), "dims": len(mean)}
    return summary
