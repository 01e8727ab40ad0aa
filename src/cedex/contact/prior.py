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


@torch.no_grad()
def calibrate_sample_density(model: ContactCVAE, objs: list[ObjectMaps], samples: int, threshold: float,
                             seed: int, max_objects: int = 64, rule=None, rounds: int = 5) -> dict:
    """Set ``model.prior_logit_bias`` so that maps sampled on ``objs`` (the training objects; at
    most ``max_objects``, spread over the list) have the share of points at or above ``threshold``
    that those objects' own maps have.

    Why: a decoder unsure where on an unseen shape a patch goes predicts a blur of possible
    patches, each below the threshold (L1 is minimised by the median, "no contact"), so sampled
    maps come out several times fainter than real ones. One constant shift of the logits keeps
    every map's ranking of points and moves its level; it is fitted on training objects only.
    For plain sampling the share is a step function of the shift, so the shift is an exact
    quantile of the pooled logits. With a sampler ``rule`` (SampleConfig.opposed: which maps are
    kept depends on the shift) the quantile is taken again on the maps the rule keeps, ``rounds``
    times; the share reached is measured on a last draw and reported.
    """
    from ..seeding import torch_generator
    from .evaluate import sample_object

    model.eval()
    model.prior_logit_bias.zero_()
    step = max(1, len(objs) // max_objects)
    chosen = objs[::step][:max_objects]
    logits, data_on, data_n = [], 0, 0
    for o in chosen:
        g = torch_generator(seed, "contact-density-calibration", o.object_id)
        feat = object_features(model, o)
        z_c, _ = model.sample_latents(samples, g, dtype=feat.dtype)
        logits.append(model.contact_decoder(feat, z_c)[0].reshape(-1).double())
        data_on += int((o.contact >= threshold).sum())
        data_n += o.contact.numel()
    target = data_on / max(1, data_n)
    logit_t = float(torch.logit(torch.tensor(threshold, dtype=torch.float64)))

    def fit(pooled: torch.Tensor) -> float:
        # share(b) = mean(logit + b >= logit_t): b = logit_t - the (1 - target) quantile
        return logit_t - float(torch.quantile(pooled, min(1.0, max(0.0, 1.0 - target))))

    def ruled_logits(bias: float) -> torch.Tensor:
        out = []
        for o in chosen:
            g = torch_generator(seed, "contact-density-calibration", o.object_id)
            c, _ = sample_object(model, o.points, o.normals, samples, g, rule=rule)
            out.append(torch.logit(torch.as_tensor(c, dtype=torch.float64), eps=1e-7).reshape(-1) - bias)
        return torch.cat(out)

    pooled = torch.cat(logits)
    before = float((pooled >= logit_t).double().mean())
    bias = fit(pooled)
    model.prior_logit_bias.fill_(bias)
    ruled = rule is not None and getattr(rule, "opposed", False)
    if ruled:
        for _ in range(rounds):
            bias = fit(ruled_logits(bias))
            model.prior_logit_bias.fill_(bias)
        pooled = ruled_logits(bias)
    after = float((pooled + bias >= logit_t).double().mean())
    return {"objects": len(chosen), "samples": samples, "data_share": target, "sample_share_before": before,
            "sample_share_after": after, "logit_bias": bias, "rule": "opposed" if ruled else "plain"}
