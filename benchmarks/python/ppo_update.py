#!/usr/bin/python3
"""Reference timing: one MAPPO update (E epochs x M minibatches over one rollout) written the way
PyTorch PPO code is (CleanRL's ppo_continuous_action.py, MAPPO's r_mappo.py): one nn.Module for
the shared policy mean and one for the centralised value, a log-std nn.Parameter, torch.distributions
Normal, the tanh-squashed entropy by reparameterisation, the clipped surrogate, the clipped Huber
value loss on ValueNorm targets, clip_grad_norm_, Adam. It reads the rollout ppo_benchmark wrote
(the same batch), runs `updates` updates on it and prints "ppo_update_ms <median>".

Run with Debian's python3-torch, one thread (as ppo_benchmark's native update):
  /usr/bin/python3 ppo_update.py ROLLOUT.bin updates
"""
import math
import statistics
import struct
import sys
import time

import torch
import torch.nn as nn


def read(path):
    with open(path, "rb") as f:
        head = struct.unpack("<12q", f.read(96))
        T, B, n, O, A, hidden, layers, epochs, minibatches, value_dim, critic_hidden, critic_layers = head
        def floats(count):
            return torch.frombuffer(bytearray(f.read(4 * count)), dtype=torch.float32)
        obs = floats(T * B * n * O).view(T * B, n, O)
        pre = floats(T * B * n * A).view(T * B, n, A)
        eps = floats(T * B * n * A).view(T * B, n, A)
        logp = floats(T * B * n).view(T * B, n)
        adv = floats(T * B * n).view(T * B, n)
        ret = floats(T * B * n).view(T * B, n)
        vold = floats(T * B * n).view(T * B, n)
    return dict(T=T, B=B, n=n, O=O, A=A, hidden=hidden, layers=layers, epochs=epochs,
                minibatches=minibatches, value_dim=value_dim, critic_hidden=critic_hidden,
                critic_layers=critic_layers, obs=obs, pre=pre, eps=eps, logp=logp, adv=adv, ret=ret, vold=vold)


def mlp(inp, hidden, layers, out):
    mods, width = [], inp
    for _ in range(layers):
        mods += [nn.Linear(width, hidden), nn.Tanh()]
        width = hidden
    mods.append(nn.Linear(width, out))
    return nn.Sequential(*mods)


def main():
    torch.set_num_threads(1)
    r = read(sys.argv[1])
    updates = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    n, O, A = r["n"], r["O"], r["A"]
    actor = mlp(O, r["hidden"], r["layers"], A)
    log_std = nn.Parameter(torch.zeros(A))
    critic = mlp(r["value_dim"], r["critic_hidden"], r["critic_layers"], 1)
    popt = torch.optim.Adam(list(actor.parameters()) + [log_std], lr=7e-4, eps=1e-5)
    vopt = torch.optim.Adam(critic.parameters(), lr=7e-4, eps=1e-5)
    clip, vclip, ent_coef, max_norm, delta = 0.2, 0.2, 0.01, 10.0, 10.0
    total = r["T"] * r["B"]
    R = total // r["minibatches"]
    # the centralised value's input: o_i then the others' observations
    obs = r["obs"]
    order = [[i] + [j for j in range(n) if j != i] for i in range(n)]
    value_in = torch.stack([obs[:, o].reshape(total, -1) for o in order], 1)  # [TB, n, n O]
    times = []
    for _ in range(updates):
        start = time.perf_counter()
        for _epoch in range(r["epochs"]):
            perm = torch.randperm(total)
            for m in range(r["minibatches"]):
                idx = perm[m * R:(m + 1) * R]
                o, x, e = obs[idx], r["pre"][idx], r["eps"][idx]
                mu = actor(o)
                std = log_std.exp()
                dist = torch.distributions.Normal(mu, std)
                lp = dist.log_prob(x).sum(-1)
                ratio = (lp - r["logp"][idx]).exp()
                a = r["adv"][idx]
                surr = torch.min(ratio * a, ratio.clamp(1 - clip, 1 + clip) * a)
                xt = mu + std * e
                log_pi = dist.log_prob(xt).sum(-1) - (2 * (math.log(2) - xt - nn.functional.softplus(-2 * xt))).sum(-1)
                loss = -surr.mean() + ent_coef * log_pi.mean()
                popt.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(list(actor.parameters()) + [log_std], max_norm)
                popt.step()
                with torch.no_grad():
                    log_std.clamp_(-5, 1)
                v = critic(value_in[idx]).squeeze(-1)
                old = r["vold"][idx]
                target = r["ret"][idx]
                clipped = old + (v - old).clamp(-vclip, vclip)
                hl = nn.functional.huber_loss
                vloss = torch.max(hl(v, target, reduction="none", delta=delta),
                                  hl(clipped, target, reduction="none", delta=delta)).mean()
                vopt.zero_grad()
                vloss.backward()
                nn.utils.clip_grad_norm_(critic.parameters(), max_norm)
                vopt.step()
        times.append((time.perf_counter() - start) * 1e3)
    print(f"ppo_update_ms {statistics.median(times):.3f}")


if __name__ == "__main__":
    main()
