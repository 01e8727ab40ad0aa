"""The contact CVAE: p(C^h, P^h | O) = p(P^h | C^h, O) p(C^h | O) (docs/design.md, "The method").

F^o = PointNet++(O) per point. Contact: encoder q(z_c | C^h, O), decoder D_c(z_c, F^o) ->
C (N,) in [0, 1]. Parts: encoder q(z_p | P^h, C^h, O), decoder D_p(z_p, C^h, F^o) -> logits
(N, 16). Sampling draws z_c, z_p ~ N(0, I); the part decoder sees the sampled contact map.

Maps come grouped by object, (B objects, M maps each): the backbone runs once per object and
the heads once per map. Every head's first layer is split into an object term (computed
once, (B, N, H)) and a per-map term, so a map costs a few (N, H) x (H, H) products.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from .config import ModelConfig, TrainConfig
from .pointnet2 import Geometry, PointNet2, mlp


def _gaussian_head(x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    mu, logvar = x.chunk(2, dim=-1)
    return mu, logvar.clamp(-10.0, 6.0)


class ContactEncoder(nn.Module):
    """q(z_c | C^h, O): object point features h_i, pooled with the contact as weights (max of
    c_i h_i and the contact-weighted mean), then a small MLP to (mu, log sigma^2)."""

    def __init__(self, c_in: int, hidden: int, z: int):
        super().__init__()
        self.point = mlp(c_in, (hidden, hidden))
        self.head = nn.Sequential(nn.Linear(2 * hidden + 1, 2 * hidden), nn.ReLU(), nn.Linear(2 * hidden, 2 * z))

    def forward(self, feat: torch.Tensor, contact: torch.Tensor):
        h = self.point(feat)  # (B, N, H), once per object
        w = contact[..., None]  # (B, M, N, 1)
        mx = (w * h[:, None]).amax(dim=2)
        mass = contact.sum(dim=2, keepdim=True)
        mean = torch.einsum("bmn,bnh->bmh", contact, h) / (mass + 1e-3)
        return _gaussian_head(self.head(torch.cat([mx, mean, torch.log1p(mass)], dim=-1)))


class FiLMHead(nn.Module):
    """Per-point MLP on object features modulated by a per-map code: relu(W1 F) * (1 + gamma(code))
    + beta(code) (+ a per-point per-map input), then relu(W2 .) and a linear output."""

    def __init__(self, c_in: int, code: int, hidden: int, out: int, point_input: int = 0):
        super().__init__()
        self.obj = mlp(c_in, (hidden,))
        self.film = nn.Linear(code, 2 * hidden)
        self.val = nn.Linear(point_input, hidden, bias=False) if point_input else None
        self.l2 = nn.Linear(hidden, hidden)
        self.out = nn.Linear(hidden, out)

    def forward(self, feat: torch.Tensor, code: torch.Tensor, point_input: torch.Tensor | None = None) -> torch.Tensor:
        gamma, beta = self.film(code).chunk(2, dim=-1)  # (B, M, H)
        h = self.obj(feat)[:, None] * (1.0 + gamma[:, :, None]) + beta[:, :, None]
        if self.val is not None:
            h = h + self.val(point_input)
        return self.out(F.relu(self.l2(F.relu(h))))


class ContactDecoder(nn.Module):
    """D_c(z_c, F^o) -> contact logits (B, M, N)."""

    def __init__(self, c_in: int, hidden: int, z: int, tokens: int = 0):
        super().__init__()
        self.tokens = tokens
        if tokens:
            self.keys = mlp(c_in, (hidden, hidden), last_act=False)
            self.query = nn.Sequential(nn.Linear(z, 4 * hidden), nn.ReLU(), nn.Linear(4 * hidden, tokens * (hidden + 1)))
        else:
            self.head = FiLMHead(c_in, z, hidden, 1)

    def forward(self, feat: torch.Tensor, z: torch.Tensor) -> torch.Tensor:
        if not self.tokens:
            return self.head(feat, z).squeeze(-1)
        k = self.keys(feat)  # (B, N, H)
        q = self.query(z).unflatten(-1, (self.tokens, -1))  # (B, M, T, H+1)
        s = torch.einsum("bnh,bmth->bmtn", k, q[..., :-1]) / k.shape[-1] ** 0.5 + q[..., -1:]
        return torch.logsumexp(s, dim=2)


class PartEncoder(nn.Module):
    """q(z_p | P^h, C^h, O): point features pooled per part with weights C^h * [P^h = b]."""

    def __init__(self, c_in: int, hidden: int, n_parts: int, z: int):
        super().__init__()
        self.point = mlp(c_in, (hidden, hidden))
        self.head = nn.Sequential(nn.Linear(n_parts * (hidden + 1), 4 * z), nn.ReLU(), nn.Linear(4 * z, 2 * z))

    def forward(self, feat: torch.Tensor, contact: torch.Tensor, part_onehot: torch.Tensor):
        h = self.point(feat)  # (B, N, H)
        w = contact[..., None] * part_onehot  # (B, M, N, P)
        mass = w.sum(dim=2)  # (B, M, P)
        pooled = torch.einsum("bmnp,bnh->bmph", w, h) / (mass[..., None] + 1e-3)
        x = torch.cat([pooled, torch.log1p(mass)[..., None]], dim=-1).flatten(-2)
        return _gaussian_head(self.head(x))


class PartDecoder(nn.Module):
    """D_p(z_p, C^h, F^o) -> part logits (B, M, N, P); sees each point's contact and the map's
    contact-weighted mean feature (where the contact is).

    With ``tokens``: the code gives T tokens, each a query and part logits; a point takes the
    softmax-over-tokens mixture of the tokens' logits by query-key affinity (one token ~ one
    part's patch), plus a per-point FiLM correction."""

    def __init__(self, c_in: int, hidden: int, n_parts: int, z: int, tokens: int = 0):
        super().__init__()
        self.tokens = tokens
        self.n_parts = n_parts
        self.ctx = nn.Linear(c_in, hidden)
        self.head = FiLMHead(c_in, z + hidden, hidden, n_parts, point_input=1) if not tokens else None
        if tokens:
            self.keys = mlp(c_in, (hidden, hidden), last_act=False)
            self.query = nn.Sequential(nn.Linear(z + hidden, 4 * hidden), nn.ReLU(),
                                       nn.Linear(4 * hidden, tokens * (hidden + 1 + n_parts)))

    def forward(self, feat: torch.Tensor, contact: torch.Tensor, z: torch.Tensor) -> torch.Tensor:
        u = self.ctx(feat)  # (B, N, H)
        g = torch.einsum("bmn,bnh->bmh", contact, u) / (contact.sum(dim=2, keepdim=True) + 1e-3)
        code = torch.cat([z, g], dim=-1)
        if not self.tokens:
            return self.head(feat, code, contact[..., None])
        k = self.keys(feat)
        q = self.query(code).unflatten(-1, (self.tokens, -1))  # (B, M, T, H+1+P)
        H = k.shape[-1]
        a = torch.softmax(torch.einsum("bnh,bmth->bmnt", k, q[..., :H]) / H ** 0.5 + q[..., H][:, :, None], dim=-1)
        return torch.einsum("bmnt,bmtp->bmnp", a, q[..., H + 1:])


def kl_divergence(mu: torch.Tensor, logvar: torch.Tensor) -> torch.Tensor:
    """KL(N(mu, exp(logvar)) || N(0, I)) summed over the latent dimensions."""
    return -0.5 * (1.0 + logvar - mu * mu - logvar.exp()).sum(dim=-1)


class ContactCVAE(nn.Module):
    def __init__(self, cfg: ModelConfig):
        super().__init__()
        self.cfg = cfg
        C, P = cfg.feature_dim + 3 * (1 + 2 * cfg.fourier_bands), cfg.n_parts
        self.backbone = PointNet2(cfg)
        self.contact_encoder = ContactEncoder(C, cfg.encoder_hidden, cfg.latent_contact)
        self.contact_decoder = ContactDecoder(C, cfg.decoder_hidden, cfg.latent_contact, cfg.decoder_tokens)
        self.part_encoder = PartEncoder(C, cfg.part_pool_hidden, P, cfg.latent_part)
        self.part_decoder = PartDecoder(C, cfg.decoder_hidden, P, cfg.latent_part, cfg.part_tokens)
        # the latent prior samples are drawn from: z = mean + chol @ eps, eps ~ N(0, I). N(0, I)
        # (the training prior) until fit_latent_prior replaces it by the aggregate posterior
        for name, z in (("c", cfg.latent_contact), ("p", cfg.latent_part)):
            self.register_buffer(f"prior_{name}_mean", torch.zeros(z))
            self.register_buffer(f"prior_{name}_chol", torch.eye(z))
        # added to the contact logits of sampled maps (decode), 0 unless calibrate_sample_density set it
        self.register_buffer("prior_logit_bias", torch.zeros(()))
        self.reset_parameters()

    def reset_parameters(self) -> None:
        """He initialisation (the layers feed ReLUs; torch's default shrinks activations ~2x a
        layer, which starves this deep a stack), zero biases, FiLM starting at identity."""
        for m in self.modules():
            if isinstance(m, nn.Linear):
                nn.init.kaiming_normal_(m.weight, nonlinearity="relu")
                if m.bias is not None:
                    nn.init.zeros_(m.bias)
        heads = [d.head for d in (self.contact_decoder, self.part_decoder) if getattr(d, "head", None) is not None]
        for head in heads:
            nn.init.normal_(head.film.weight, std=0.1 / head.film.in_features ** 0.5)
            nn.init.normal_(head.out.weight, std=0.1 / head.out.in_features ** 0.5)
        for enc in (self.contact_encoder.head[-1], self.part_encoder.head[-1]):
            # posterior std starts at exp(-2) ~ 0.14: the decoder sees the code, not the noise
            nn.init.normal_(enc.weight, std=1.0 / enc.in_features ** 0.5)
            with torch.no_grad():
                z = enc.out_features // 2
                enc.weight[z:] *= 0.1
                enc.bias[z:] = -4.0
        if not self.cfg.decoder_tokens:
            nn.init.constant_(self.contact_decoder.head.out.bias, -2.0)
        else:
            last = self.contact_decoder.query[-1]
            nn.init.normal_(last.weight, std=0.3 / last.in_features ** 0.5)
            b = last.bias.detach().view(self.cfg.decoder_tokens, -1)
            b[:, -1] = -2.0 - torch.log(torch.tensor(float(self.cfg.decoder_tokens)))  # sigmoid(-2) ~ 0.12, about a map's mean

    def features(self, xyz: torch.Tensor, normals: torch.Tensor, geom: Geometry) -> torch.Tensor:
        """F^o (B, N, C): PointNet++ features and a Fourier encoding of the (scaled) position."""
        x = xyz * self.cfg.coord_scale
        enc = [x]
        for k in range(self.cfg.fourier_bands):
            enc += [torch.sin((2.0 ** k) * torch.pi * x), torch.cos((2.0 ** k) * torch.pi * x)]
        return torch.cat([self.backbone(xyz, normals, geom)] + enc, dim=-1)

    def forward(self, feat: torch.Tensor, contact: torch.Tensor, part_onehot: torch.Tensor,
                generator: torch.Generator | None = None) -> dict[str, torch.Tensor]:
        """Training pass on maps (B, M, N) / (B, M, N, P) of objects with features ``feat``."""
        mu_c, lv_c = self.contact_encoder(feat, contact)
        mu_p, lv_p = self.part_encoder(feat, contact, part_onehot)
        gdev = generator.device if generator is not None else mu_c.device
        eps_c = torch.randn(mu_c.shape, generator=generator, dtype=mu_c.dtype, device=gdev).to(mu_c.device)
        eps_p = torch.randn(mu_p.shape, generator=generator, dtype=mu_p.dtype, device=gdev).to(mu_p.device)
        z_c = mu_c + (0.5 * lv_c).exp() * eps_c
        z_p = mu_p + (0.5 * lv_p).exp() * eps_p
        return {
            "contact_logits": self.contact_decoder(feat, z_c),
            "part_logits": self.part_decoder(feat, contact, z_p),
            "kl_contact": kl_divergence(mu_c, lv_c),
            "kl_part": kl_divergence(mu_p, lv_p),
        }

    @staticmethod
    def loss(out: dict, contact: torch.Tensor, part: torch.Tensor, beta: float, cfg: TrainConfig):
        """The contact term (``cfg.contact_loss``: L1 on C^h, or per-point Bernoulli cross-entropy
        with contacted points weighted ``cfg.contact_pos_weight``) + lambda_p CE on P^h (weighted by
        C^h) + beta lambda_KL KL; returns (total, terms). ``l1`` is logged either way."""
        logits_c = out["contact_logits"]
        err = (torch.sigmoid(logits_c) - contact).abs()
        l1 = err.mean()  # reported; the optimised term is one of the two below
        if cfg.contact_loss == "bce":
            # -(w c log s + (1 - c) log(1 - s)): its minimum over s is w c / (w c + 1 - c), so
            # w > 1 moves an unsure point's prediction up instead of toward the median's "no contact"
            bce = F.binary_cross_entropy_with_logits(logits_c, contact, reduction="none",
                                                     pos_weight=torch.tensor(cfg.contact_pos_weight, dtype=logits_c.dtype,
                                                                             device=logits_c.device))
            term_c = bce.mean()
        else:
            term_c = (err * (1.0 + cfg.contact_weight * contact)).mean() / (1.0 + cfg.contact_weight * contact.mean().detach())
        logits = out["part_logits"]
        ce = F.cross_entropy(logits.reshape(-1, logits.shape[-1]), part.reshape(-1), reduction="none").reshape(part.shape)
        ce = (ce * contact).sum() / contact.sum().clamp_min(1e-6)
        kl = (out["kl_contact"] + out["kl_part"]).mean()
        total = term_c + cfg.lambda_part * ce + beta * cfg.lambda_kl * kl
        return total, {"loss": total.detach(), "l1": l1.detach(), "ce": ce.detach(), "kl": kl.detach(),
                       "kl_contact": out["kl_contact"].mean().detach(), "kl_part": out["kl_part"].mean().detach()}

    @torch.no_grad()
    def reconstruct(self, feat: torch.Tensor, contact: torch.Tensor, part_onehot: torch.Tensor):
        """Decode the posterior means: contact (B, M, N), part probabilities (B, M, N, P)."""
        mu_c, _ = self.contact_encoder(feat, contact)
        mu_p, _ = self.part_encoder(feat, contact, part_onehot)
        c = torch.sigmoid(self.contact_decoder(feat, mu_c))
        p = torch.softmax(self.part_decoder(feat, contact, mu_p), dim=-1)
        return c, p

    def sample_latents(self, k: int, generator: torch.Generator, dtype=torch.float32, device="cpu"):
        """z_c (1, k, Zc), z_p (1, k, Zp) from the sampling prior (N(0, I) unless fitted), the
        standard normal draws taken in that order."""
        e_c = torch.randn((1, k, self.cfg.latent_contact), generator=generator, dtype=dtype, device=device)
        e_p = torch.randn((1, k, self.cfg.latent_part), generator=generator, dtype=dtype, device=device)

        def warp(e, mean, chol):
            return mean.to(e) + e @ chol.to(e).T

        return warp(e_c, self.prior_c_mean, self.prior_c_chol), warp(e_p, self.prior_p_mean, self.prior_p_chol)

    @property
    def prior_fitted(self) -> bool:
        z = self.prior_c_mean
        return bool(z.abs().sum() > 0 or (self.prior_c_chol - torch.eye(len(z), device=z.device)).abs().sum() > 0)

    @torch.no_grad()
    def decode(self, feat: torch.Tensor, z_c: torch.Tensor, z_p: torch.Tensor):
        """Maps of one object (feat (1, N, C)) from latents (1, k, Z): contact (k, N) and part
        probabilities (k, N, P); the part decoder sees the decoded contact map. The contact logits
        get the sampler's density calibration ``prior_logit_bias`` (0 unless fitted)."""
        c = torch.sigmoid(self.contact_decoder(feat, z_c) + self.prior_logit_bias.to(feat.dtype))
        p = torch.softmax(self.part_decoder(feat, c, z_p), dim=-1)
        return c[0], p[0]

def parameter_count(model: nn.Module) -> int:
    return sum(p.numel() for p in model.parameters())
