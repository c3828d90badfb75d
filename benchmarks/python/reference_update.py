#!/usr/bin/python3
"""Reference timing: one SPA-MARL / MADDPG update of 3 agents, written the way typical PyTorch
MADDPG code is (one nn.Module and one Adam per network and agent, autograd, a loop over agents).

Prints "<algo>_us <median microseconds per update of all agents>" lines for learn_benchmark.
Run with Debian's python3-torch: /usr/bin/python3 reference_update.py [updates]
"""
import statistics
import sys
import time

import torch
import torch.nn as nn

N, OBS, ACT, HID, BATCH, BUF = 3, 15, 2, 64, 32, 10000
GAMMA, TAU = 0.95, 0.0004


def mlp(inp, out, tanh_out):
    layers = [nn.Linear(inp, HID), nn.Tanh(), nn.Linear(HID, HID), nn.Tanh(),
              nn.Linear(HID, HID), nn.Tanh(), nn.Linear(HID, out)]
    if tanh_out:
        layers.append(nn.Tanh())
    return nn.Sequential(*layers)


def wrap(x):
    return x - 2 * torch.floor((x + 1) / 2)


class Agent:
    def __init__(self):
        self.actor = mlp(OBS, ACT, True)
        self.critic = mlp(N * (OBS + ACT), 1, False)
        self.target_actor = mlp(OBS, ACT, True)
        self.target_critic = mlp(N * (OBS + ACT), 1, False)
        self.target_actor.load_state_dict(self.actor.state_dict())
        self.target_critic.load_state_dict(self.critic.state_dict())
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=1e-3)
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=1e-3)


def update(agents, buf, spa):
    obs, act, rew, obs2, mu, mu2, term = buf
    for i, ag in enumerate(agents):
        idx = torch.randint(0, BUF, (BATCH,))
        o, a, r, o2 = obs[idx], act[idx], rew[idx, i], obs2[idx]
        m, m2, nt = mu[idx], mu2[idx], 1.0 - term[idx]
        with torch.no_grad():
            a2 = [agents[j].target_actor(o2[:, j]) for j in range(N)]
            q = ag.target_critic(torch.cat([o2.flatten(1), torch.cat(a2, 1)], 1)).squeeze(1)
            if spa:
                a2[i] = m2[:, i]
                q = torch.max(q, ag.target_critic(
                    torch.cat([o2.flatten(1), torch.cat(a2, 1)], 1)).squeeze(1))
            y = r + GAMMA * nt * q
        q = ag.critic(torch.cat([o.flatten(1), a.flatten(1)], 1)).squeeze(1)
        loss = ((q - y) ** 2).mean()
        ag.critic_opt.zero_grad()
        loss.backward()
        ag.critic_opt.step()

        pi = ag.actor(o[:, i])
        parts = [a[:, j] for j in range(N)]
        parts[i] = pi
        q_pi = ag.critic(torch.cat([o.flatten(1), torch.cat(parts, 1)], 1)).squeeze(1)
        loss = -q_pi.mean()
        if spa:
            with torch.no_grad():
                parts[i] = m[:, i]
                q_mu = ag.critic(torch.cat([o.flatten(1), torch.cat(parts, 1)], 1)).squeeze(1)
            mask = (q_mu > q_pi.detach()).float()
            alpha = q_pi.abs().mean().detach()
            d = pi - m[:, i]
            dist = d[:, 0] ** 2 + wrap(d[:, 1]) ** 2
            loss = loss + alpha * (dist * mask).mean()
        ag.actor_opt.zero_grad()
        loss.backward()
        ag.actor_opt.step()
    with torch.no_grad():
        for ag in agents:
            for net, tgt in ((ag.actor, ag.target_actor), (ag.critic, ag.target_critic)):
                for p, tp in zip(net.parameters(), tgt.parameters()):
                    tp.mul_(1 - TAU).add_(p, alpha=TAU)


def main():
    updates = int(sys.argv[1]) if len(sys.argv) > 1 else 300
    torch.set_num_threads(1)
    torch.manual_seed(0)
    buf = (torch.rand(BUF, N, OBS), torch.rand(BUF, N, ACT) * 2 - 1, torch.randn(BUF, N),
           torch.rand(BUF, N, OBS), torch.rand(BUF, N, ACT) * 2 - 1,
           torch.rand(BUF, N, ACT) * 2 - 1, (torch.rand(BUF) < 0.05).float())
    print(f"torch {torch.__version__}", flush=True)
    for name, spa in (("maddpg", False), ("spa-marl", True)):
        agents = [Agent() for _ in range(N)]
        for _ in range(30):
            update(agents, buf, spa)
        times = []
        for _ in range(updates):
            t0 = time.perf_counter()
            update(agents, buf, spa)
            times.append(time.perf_counter() - t0)
        print(f"{name}_us {statistics.median(times) * 1e6:.1f}", flush=True)


if __name__ == "__main__":
    main()
