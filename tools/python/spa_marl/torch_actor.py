"""The trained actors as an ordinary PyTorch module (needs torch; nothing else in spa_marl does).

Files written by `spa-cli export --run RUN --out actor.pt` load with FlockActor.load(path), or
by hand with torch.load(path): {"format", "num_agents", "obs_dim", "act_dim", "hidden",
"shared", "state_dict"}, the state dict of the module below. This module is the one definition:
TrainedPolicy.to_torch(), the tests and docs/cli.md's snippet all use it.
"""

import torch

FORMAT = "spa-marl-actor/1"


class FlockActor(torch.nn.Module):
    """Tanh MLPs (Linear, Tanh, ..., Linear, Tanh): obs [..., n, obs_dim] -> actions
    [..., n, act_dim] in [-1, 1]. Per-agent (shared=False): one network per agent, agent i's on
    agent i's observation, n = num_agents. Shared (learner.network = set or attention): one
    network, num_agents = 1, applied to every agent's row, for any n."""

    def __init__(self, num_agents, obs_dim, act_dim, hidden, shared=False):
        super().__init__()
        if shared and num_agents != 1:
            raise ValueError(f"num_agents = {num_agents} with shared = True: a shared actor is one network (num_agents 1)")
        self.shared = bool(shared)
        self.num_agents = num_agents
        widths = [obs_dim, *hidden, act_dim]
        self.agents = torch.nn.ModuleList(
            torch.nn.Sequential(*[m for k in range(len(widths) - 1)
                                  for m in (torch.nn.Linear(widths[k], widths[k + 1]), torch.nn.Tanh())])
            for _ in range(num_agents))

    def forward(self, obs):
        if self.shared:
            return self.agents[0](obs)
        if obs.shape[-2] != self.num_agents:
            # without this, a [.., m, obs_dim] input of m != n would give n rows silently (or fail
            # deep in indexing)
            raise ValueError(f"observations of shape {tuple(obs.shape)}: expected [..., {self.num_agents}, "
                             f"obs_dim] (one actor per agent)")
        return torch.stack([net(obs[..., i, :]) for i, net in enumerate(self.agents)], dim=-2)

    @classmethod
    def from_weights(cls, w):
        """From TrainedPolicy.weights(): layer k of agent a is W [in, out] with y = x @ W + b."""
        actor = cls(w["num_agents"], w["obs_dim"], w["act_dim"], w["hidden"], w.get("shared", False))
        with torch.no_grad():
            for a, net in enumerate(actor.agents):
                for k, (weight, bias) in enumerate(w["layers"]):
                    net[2 * k].weight.copy_(torch.from_numpy(weight[a].T.copy()))
                    net[2 * k].bias.copy_(torch.from_numpy(bias[a].copy()))
        return actor

    @classmethod
    def load(cls, path):
        """From a file of `spa-cli export --run RUN --out PATH`."""
        # not weights_only: torch::pickle_save tags the top-level dict with a type the
        # weights-only unpickler refuses (and newer PyTorch defaults to weights_only=True)
        d = torch.load(path, weights_only=False)
        if not isinstance(d, dict) or d.get("format") != FORMAT:
            raise ValueError(f"'{path}' is not an actor file of spa-cli export (format {FORMAT})")
        actor = cls(d["num_agents"], d["obs_dim"], d["act_dim"], list(d["hidden"]), d.get("shared", False))
        actor.load_state_dict(d["state_dict"])
        return actor
