"""The fitted sampling prior: the aggregate posterior of the training maps."""

from __future__ import annotations

import pytest
import torch

from cedex.contact.checkpoint import load_checkpoint
from cedex.contact.data import expand_data_args, load_objects, split_objects
from cedex.contact.evaluate import object_features
from cedex.contact.model import ContactCVAE
from cedex.contact.prior import aggregate_posterior, fit_latent_prior


def test_unfitted_model_samples_the_standard_normal(tiny_config):
    """Before fitting, sample_latents is exactly the N(0, I) draw of the generator."""
    model = ContactCVAE(tiny_config.model)
    assert not model.prior_fitted
    g1, g2 = torch.Generator().manual_seed(5), torch.Generator().manual_seed(5)
    z_c, z_p = model.sample_latents(7, g1)
    assert torch.equal(z_c, torch.randn((1, 7, tiny_config.model.latent_contact), generator=g2))
    assert torch.equal(z_p, torch.randn((1, 7, tiny_config.model.latent_part), generator=g2))


def test_fitted_prior_is_the_aggregate_posterior(trained, dataset_dir):
    """Mean and covariance agree with a one-map-at-a-time computation of the posteriors, and
    20 000 samples have that mean and covariance."""
    out, rc = trained
    assert rc == 0
    ck = load_checkpoint(out)
    model = ck.model
    objs, _ = load_objects(expand_data_args([dataset_dir]), ck.config.model)
    train_objs, _ = split_objects(objs, (), ck.config.train.val_fraction, ck.config.train.seed)
    mus, vars_ = [], []
    with torch.no_grad():
        for o in train_objs:
            feat = object_features(model, o)
            for m in range(o.n_maps):
                mu, lv = model.contact_encoder(feat, o.contact[m][None, None])
                mus.append(mu[0, 0].double())
                vars_.append(lv[0, 0].double().exp())
    mu, var = torch.stack(mus), torch.stack(vars_)
    want_mean = mu.mean(0)
    want_cov = torch.cov(mu.T) + torch.diag(var.mean(0))
    got = aggregate_posterior(model, train_objs)["c"]
    assert torch.allclose(got[0], want_mean, atol=1e-5)
    assert torch.allclose(got[1], want_cov, atol=1e-5)

    summary = fit_latent_prior(model, train_objs)
    assert model.prior_fitted and summary["z_c"]["dims"] == ck.config.model.latent_contact
    z_c, _ = model.sample_latents(20000, torch.Generator().manual_seed(0))
    z = z_c[0].double()
    assert torch.allclose(z.mean(0), want_mean, atol=0.05 * float(want_cov.diagonal().max()) ** 0.5 + 1e-3)
    assert torch.allclose(torch.cov(z.T), want_cov, atol=0.06 * float(want_cov.diagonal().max()))


def test_trained_checkpoint_carries_its_prior_and_old_ones_load(trained, tmp_path):
    """cedex contact train fits the prior (train.fit_prior); a checkpoint without the prior
    buffers (written before them) loads with N(0, I)."""
    out, _ = trained
    ck = torch.load(out, weights_only=True)
    assert "prior_c_chol" in ck["state_dict"]
    assert load_checkpoint(out).model.prior_fitted
    assert isinstance(ck["stats"]["prior"], dict)
    for k in [k for k in ck["state_dict"] if k.startswith("prior_")]:
        del ck["state_dict"][k]
    old = tmp_path / "old.pt"
    torch.save(ck, old)
    assert not load_checkpoint(old).model.prior_fitted


def test_density_calibration_matches_the_data_share_and_survives_a_checkpoint(trained, dataset_dir, tmp_path):
    """After calibration, maps sampled (through the sampling path, sample_object) on the same
    training objects have the data's share of contacted points; the bias is a single shift that
    keeps each map's order of points, and it is saved and loaded with the checkpoint."""
    from cedex.contact.checkpoint import save_checkpoint
    from cedex.contact.evaluate import sample_object
    from cedex.contact.prior import calibrate_sample_density
    from cedex.seeding import torch_generator

    out, rc = trained
    ck = load_checkpoint(out)
    model = ck.model
    objs, _ = load_objects(expand_data_args([dataset_dir]), ck.config.model)
    train_objs, _ = split_objects(objs, (), ck.config.train.val_fraction, ck.config.train.seed)
    o = train_objs[0]
    before, _ = sample_object(model, o.points, o.normals, 8, torch_generator(3, "t", o.object_id))
    rep = calibrate_sample_density(model, train_objs, samples=8, threshold=0.5, seed=0)
    want = sum(int((x.contact >= 0.5).sum()) for x in train_objs) / sum(x.contact.numel() for x in train_objs)
    assert rep["data_share"] == pytest.approx(want)
    assert abs(rep["sample_share_after"] - want) <= 2.0 / (8 * o.contact.shape[1] * len(train_objs))
    # recomputed independently through the sampling path, with the calibration's own draws
    on = n = 0
    for x in train_objs:
        c, _ = sample_object(model, x.points, x.normals, 8, torch_generator(0, "contact-density-calibration", x.object_id))
        on, n = on + int((c >= 0.5).sum()), n + c.size
    assert on / n == pytest.approx(want, abs=0.002)
    after, _ = sample_object(model, o.points, o.normals, 8, torch_generator(3, "t", o.object_id))
    lb = torch.logit(torch.as_tensor(before, dtype=torch.float64).clamp(1e-6, 1 - 1e-6))
    la = torch.logit(torch.as_tensor(after, dtype=torch.float64).clamp(1e-6, 1 - 1e-6))
    inner = (torch.as_tensor(before) > 1e-4) & (torch.as_tensor(before) < 1 - 1e-4) & (torch.as_tensor(after) < 1 - 1e-4) \
        & (torch.as_tensor(after) > 1e-4)
    assert torch.allclose((la - lb)[inner], torch.full_like(la[inner], rep["logit_bias"]), atol=1e-3)
    p = tmp_path / "cal.pt"
    save_checkpoint(p, model, ck.config, data_hash=ck.data_hash, data_files=ck.data_files, stats=ck.stats,
                    evaluation=ck.evaluation, history=ck.history)
    assert float(load_checkpoint(p).model.prior_logit_bias) == pytest.approx(rep["logit_bias"])
    assert float(ck.model.prior_logit_bias) == pytest.approx(rep["logit_bias"])  # calibrated in place
    assert float(load_checkpoint(out).model.prior_logit_bias) == 0.0  # not calibrated in training
