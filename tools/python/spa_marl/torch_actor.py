"""The trained actors as an ordinary PyTorch module (needs torch; nothing else in spa_marl does).

Files written by `spa-cli export --run RUN --out actor.pt` load with FlockActor.load(path), or
by hand with torch.load(path): {"format", "num_agents", "obs_dim", "act_dim", "hidden",
"state_dict"}, the state dict of the module below.
"""

import torch

FORMAT = "spa-marl-actor/1"


class FlockActor(torch.nn.Module):
    """One tanh MLP per agent (Linear, Tanh, ..., Linear, Tanh): obs [..., n, obs_dim] ->
    actions [..., n, act_dim] in [-1, 1], agent i's network on agent i's observation."""

    def __init__(self, num_agents, obs_dim, act_dim, hidden):
        super().__init__()
        widths = [obs_dim, *hidden, act_dim]
        self.agents = torch.nn.ModuleList(
            torch.nn.Sequential(*[m for k in range(len(widths) - 1)
                                  for m in (torch.nn.Linear(widths[k], widths[k + 1]), torch.nn.Tanh())])
            for _ in range(num_agents))

    def forward(self, obs):
        return torch.stack([net(obs[..., i, :]) for i, net in enumerate(self.agents)], dim=-2)

    @classmethod
    def from_weights(cls, w):
        """From TrainedPolicy.weights(): layer k of agent a is W [in, out] with y = x @ W + b."""
        actor = cls(w["num_agents"], w["obs_dim"], w["act_dim"], w["hidden"])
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
        actor = cls(d["num_agents"], d["obs_dim"], d["act_dim"], list(d["hidden"]))
        actor.load_state_dict(d["state_dict"])
        return actor
