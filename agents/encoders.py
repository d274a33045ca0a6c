"""Policy networks for the shared-parameter swarm policy: a permutation-invariant neighbour
encoder and a centralised critic, as Stable-Baselines3 parts (``policy_kwargs`` of :mod:`agents.train`).

| ``encoder`` | the actor's features |
| --- | --- |
| ``"mlp"`` | the flat observation as laid out (SB3's default extractor); the slot order of the link and proximity blocks is part of the input |
| ``"deepsets"`` | ``symlog`` of the agent's own blocks (everything but the link and proximity blocks), then the masked mean and max of ``phi(entity)`` over its neighbours |
| ``"attention"`` | the same, with the mean replaced by attention over the neighbours: one head whose query is a linear map of the agent's own (``symlog``) features and whose keys are a linear map of ``phi(entity)``; the masked softmax weighs ``phi(entity)`` (so an agent can attend to its nearest neighbour, or its link ahead, rather than to all alike) |

An entity of ``"deepsets"`` is one live link or one occupied proximity slot, ``dim + 4`` numbers
(six in 2D): its relative position (``(n, t)`` in a local frame, world axes in the world frame),
its distance, its ``C`` minus the agent's (``link_dC``, or ``link_C - C`` in the world frame; 0
for proximity slots), and a one-hot of its kind (link or proximity). ``phi`` is a 2-layer tanh MLP shared by
all entities, so the features do not depend on the order of the slots or on how many are live:
the same network runs with any swarm size and any ``proximity_k``. (Only the layout of the
training run fixes the number of slots the input holds.)

With ``link_order=True`` the kind is one-hot over the link slots and proximity instead
(``dim + 3 + L`` numbers for ``L`` link slots, nine in 2D on the ring): a link says which slot it
fills, ``i-2, i-1, i+1, i+2`` on the ring (:mod:`swarm_env.parts.topology`). The ring's internal
force of eq. (12) weighs its links by their place on the ring (``+5`` on ``i +- 1`` and ``-1`` on
``i +- 2`` at the paper's ``alpha``, ``beta`` and ``h = 0.1``), which a set of unlabelled links
cannot say exactly. The proximity slots stay a set. :func:`with_link_order` turns a trained
network into one with the option that acts exactly as it did, to fit on from.

| ``critic`` | the value network's features |
| --- | --- |
| ``"local"`` | the actor's (IPPO: each agent's value from its own observation) |
| ``"central"`` | the actor's, and the block ``critic_state`` (:func:`swarm_env.vector.critic_state_block`: this agent's own position, the time, and every agent's position and alive flag from ``World.state()``): MAPPO's centralised critic on the global state, fed to the value MLP as it is (the critic is used in training only, at the training swarm size; a deepsets encoder of the other agents, tried first, made training 3.7 times slower than IPPO's, measured side by side with ``python -m benchmarks.train_ppo throughput``) |

:class:`SwarmPolicy` keeps the two apart: its actor reads only the actor's features, its critic
reads both, so a decentralised actor never sees ``critic_state`` (at evaluation the block is
zero-filled, :class:`agents.policies.LearnedPolicy`).

The observation must not be normalised by running statistics for ``"deepsets"`` (the masks must
stay 0 and 1; :mod:`agents.train` sets ``norm_obs=False`` for it); ``symlog`` keeps the large
values of ``grad_C0`` and ``grad_norm`` near the bumps' peaks in range instead.
"""

from __future__ import annotations

from collections.abc import Mapping

import gymnasium
import torch
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

ENCODERS = ("mlp", "deepsets", "attention")
CRITICS = ("local", "central")
#: Blocks read as neighbour entities, not as the agent's own features.
_NEIGHBOUR_BLOCKS = ("link_rel", "link_dC", "link_mask", "link_C", "link_age", "proximity_rel", "proximity_mask")
#: the size of an entity in 2D (``dim + 4`` in general)
ENTITY_SIZE = 6


def symlog(x: torch.Tensor) -> torch.Tensor:
    """``sign(x) log(1 + |x|)``: identity-like near 0, logarithmic in the tails."""
    return torch.sign(x) * torch.log1p(torch.abs(x))


def _pool(phi: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Masked mean and max over the entity axis: ``(B, M, H), (B, M) -> (B, 2H)`` (zeros where
    no entity is live). ``phi`` is a tanh output, in (-1, 1): a masked entry moved to -2 never
    wins the max (cheaper than a ``where``, which was a third of the encoder's time)."""
    m = mask.unsqueeze(-1)
    live = phi * m
    mean = live.sum(dim=1) / m.sum(dim=1).clamp(min=1.0)
    big = (live - 2.0 * (1.0 - m)).amax(dim=1) * (mask.sum(dim=1, keepdim=True) > 0)
    return torch.cat([mean, big], dim=-1)


#: The width of ``phi`` (the entity encoder) unless a run sets ``hidden``.
HIDDEN = 32


class SwarmFeatures(BaseFeaturesExtractor):
    """The actor's features (``encoder``) followed by the critic's extra ones (``critic``), see
    the module tables; ``actor_dim`` says where the first part ends.

    ``layout`` maps block names to ``(start, stop)`` of the flat observation (the run's
    ``obs_layout``, stored in its ``config.json``)."""

    def __init__(self, observation_space: gymnasium.spaces.Box, layout: Mapping[str, tuple[int, int]],
                 encoder: str = "deepsets", critic: str = "local", hidden: int = HIDDEN, link_order: bool = False) -> None:
        if encoder not in ENCODERS:
            raise ValueError(f"encoder must be one of {ENCODERS}, got {encoder!r}")
        if not isinstance(link_order, bool):
            raise ValueError(f"link_order must be True or False, got {link_order!r}")
        if link_order and (encoder == "mlp" or "link_rel" not in layout):
            raise ValueError(f"link_order labels the link entities of the 'deepsets' and 'attention' encoders; "
                             f"encoder {encoder!r} with blocks {sorted(layout)} has none")
        if critic not in CRITICS:
            raise ValueError(f"critic must be one of {CRITICS}, got {critic!r}")
        lay = {k: slice(int(a), int(b)) for k, (a, b) in layout.items()}
        if critic == "central" and "critic_state" not in lay:
            raise ValueError("critic='central' needs the observation block 'critic_state' (BoundaryVecEnv(critic_state=True))")
        own = [k for k in lay if k not in _NEIGHBOUR_BLOCKS and k != "critic_state"]
        self._own = torch.tensor([i for k in own for i in range(lay[k].start, lay[k].stop)], dtype=torch.long)
        self.encoder, self.critic, self.hidden, self.link_order = encoder, critic, int(hidden), link_order
        self.dim = lay["grad_C"].stop - lay["grad_C"].start
        links = lay.get("link_rel")
        #: the one-hot's width: link and proximity, or each link slot and proximity (``link_order``)
        self.kinds = (links.stop - links.start) // self.dim + 1 if link_order else 2
        if encoder == "mlp":
            flat = [i for k in lay if k != "critic_state" for i in range(lay[k].start, lay[k].stop)]
            self._flat = torch.tensor(sorted(flat), dtype=torch.long)
            actor_dim = len(flat)
        else:
            actor_dim = len(self._own) + 2 * hidden
        critic_dim = 0
        if critic == "central":
            block = lay["critic_state"]
            self._state = (block.start, block.stop)
            critic_dim = block.stop - block.start
        super().__init__(observation_space, actor_dim + critic_dim)
        self.actor_dim = actor_dim
        self._lay = lay
        if encoder != "mlp":
            size = self.dim + 2 + self.kinds
            self.phi = nn.Sequential(nn.Linear(size, hidden), nn.Tanh(), nn.Linear(hidden, hidden), nn.Tanh())
        if encoder == "attention":
            self.query = nn.Linear(len(self._own), hidden)
            self.key = nn.Linear(hidden, hidden, bias=False)

    def init_kwargs(self) -> dict[str, object]:
        """The keyword arguments that rebuild this encoder, as JSON (``policy.json`` records them,
        :func:`agents.safe_policy.network_kwargs`): ``hidden`` and ``link_order`` only when they are
        not the defaults, so the exports made before either existed read the same."""
        kwargs = {"layout": {k: [s.start, s.stop] for k, s in self._lay.items()}, "encoder": self.encoder, "critic": self.critic}
        if self.hidden != HIDDEN:
            kwargs["hidden"] = self.hidden
        if self.link_order:
            kwargs["link_order"] = True
        return kwargs

    def _entities(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """``(B, L + k, dim + 2 + kinds)`` entities and ``(B, L + k)`` masks of the link and proximity blocks."""
        parts, masks = [], []
        b = obs.shape[0]
        for rel, mask, kind in (("link_rel", "link_mask", 0), ("proximity_rel", "proximity_mask", 1)):
            if rel not in self._lay:
                continue
            r = obs[:, self._lay[rel]].reshape(b, -1, self.dim)
            m = obs[:, self._lay[mask]]
            if kind == 0 and "link_dC" in self._lay:
                c = obs[:, self._lay["link_dC"]]
            elif kind == 0 and "link_C" in self._lay:  # the world frame: the neighbours' C, made relative
                c = (obs[:, self._lay["link_C"]] - obs[:, self._lay["C"]]) * m
            else:
                c = torch.zeros_like(m)
            onehot = torch.zeros(b, r.shape[1], self.kinds, dtype=obs.dtype, device=obs.device)
            if kind == 0 and self.link_order:
                onehot[..., : r.shape[1]] = torch.eye(r.shape[1], dtype=obs.dtype, device=obs.device)
            else:
                onehot[..., kind if kind == 0 else self.kinds - 1] = 1.0
            parts.append(torch.cat([r, r.norm(dim=-1, keepdim=True), c.unsqueeze(-1), onehot], dim=-1))
            masks.append(m)
        return torch.cat(parts, dim=1), torch.cat(masks, dim=1)

    def _attend(self, own: torch.Tensor, phi: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        """Attention-weighted sum and masked max of ``phi`` over the entities: ``(B, 2H)`` (zeros
        where no entity is live)."""
        q = self.query(own).unsqueeze(1)  # (B, 1, H)
        logits = (self.key(phi) * q).sum(-1) / phi.shape[-1] ** 0.5  # (B, M)
        logits = logits.masked_fill(mask <= 0, -1e9)
        weights = torch.softmax(logits, dim=-1) * mask  # all-masked rows give zeros
        attended = (weights.unsqueeze(-1) * phi).sum(1)
        return torch.cat([attended, _pool(phi, mask)[:, phi.shape[-1]:]], dim=-1)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        if self.encoder == "mlp":
            feats = obs[:, self._flat]
        else:
            ent, mask = self._entities(obs)
            own = symlog(obs[:, self._own])
            phi = self.phi(ent)
            pooled = _pool(phi, mask) if self.encoder == "deepsets" else self._attend(own, phi, mask)
            feats = torch.cat([own, pooled], dim=-1)
        if self.critic == "local":
            return feats
        a, z = self._state
        return torch.cat([feats, obs[:, a:z]], dim=-1)


class _SplitExtractor(nn.Module):
    """SB3's ``mlp_extractor`` contract (``latent_dim_pi``, ``latent_dim_vf``, ``forward``,
    ``forward_actor``, ``forward_critic``) with the actor on the first ``actor_dim`` features only."""

    def __init__(self, features_dim: int, actor_dim: int, pi: list[int], vf: list[int], activation: type[nn.Module]):
        super().__init__()
        self.actor_dim = actor_dim

        def mlp(n_in: int, sizes: list[int]) -> nn.Sequential:
            layers: list[nn.Module] = []
            for size in sizes:
                layers += [nn.Linear(n_in, size), activation()]
                n_in = size
            return nn.Sequential(*layers)

        self.policy_net, self.value_net = mlp(actor_dim, pi), mlp(features_dim, vf)
        self.latent_dim_pi = pi[-1] if pi else actor_dim
        self.latent_dim_vf = vf[-1] if vf else features_dim

    def forward(self, features: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        return self.forward_actor(features), self.forward_critic(features)

    def forward_actor(self, features: torch.Tensor) -> torch.Tensor:
        return self.policy_net(features[:, : self.actor_dim])

    def forward_critic(self, features: torch.Tensor) -> torch.Tensor:
        return self.value_net(features)


class SwarmPolicy(ActorCriticPolicy):
    """``ActorCriticPolicy`` over :class:`SwarmFeatures` whose actor reads the actor's features
    only (``net_arch`` as a dict ``{"pi": [...], "vf": [...]}`` or a list for both)."""

    def _build_mlp_extractor(self) -> None:
        arch = self.net_arch
        pi, vf = (arch.get("pi", []), arch.get("vf", [])) if isinstance(arch, dict) else (list(arch), list(arch))
        self.mlp_extractor = _SplitExtractor(self.features_dim, self.features_extractor.actor_dim, pi, vf,
                                             self.activation_fn)


def with_link_order(policy: SwarmPolicy) -> SwarmPolicy:
    """A copy of ``policy`` (a :class:`SwarmPolicy` on the ``"deepsets"`` or ``"attention"``
    encoder, without ``link_order``) whose encoder has ``link_order=True``, and that acts exactly
    as ``policy`` does: the first layer of ``phi`` reads each link slot's column with the weights
    the one "link" column had, so the one-hot over the slots sums back to it. The copy is built
    from what ``policy.json`` records of a network (:meth:`SwarmFeatures.init_kwargs`), so it
    exports and loads as any other. ``ValueError`` for a policy that has the option already or no
    such encoder."""
    fx = policy.features_extractor
    if type(policy) is not SwarmPolicy or not isinstance(fx, SwarmFeatures) or fx.encoder == "mlp" or fx.link_order:
        raise ValueError(f"with_link_order takes a SwarmPolicy on the 'deepsets' or 'attention' encoder without link_order, "
                         f"got {type(policy).__name__} with {type(fx).__name__}"
                         + (f" (encoder {fx.encoder!r}, link_order {fx.link_order})" if isinstance(fx, SwarmFeatures) else ""))
    kwargs = {"net_arch": policy.net_arch, "log_std_init": float(policy.log_std_init), "features_extractor_class": SwarmFeatures,
              "features_extractor_kwargs": fx.init_kwargs() | {"link_order": True}}
    new = SwarmPolicy(policy.observation_space, policy.action_space, lambda _: 0.0, **kwargs)
    state = policy.state_dict()
    dim = fx.dim
    for key, value in state.items():
        if key.endswith("phi.0.weight"):  # columns: rel (dim), distance, dC, link, proximity
            links = new.features_extractor.kinds - 1
            state[key] = torch.cat([value[:, : dim + 2], value[:, dim + 2 : dim + 3].expand(-1, links), value[:, dim + 3 :]], dim=1)
    new.load_state_dict(state, strict=True)
    new.set_training_mode(False)
    return new
