# %% [markdown]
# # A trade study in Python: cube size against accelerometer noise
#
# The LF model on its paper record; the linear-acceleration Allan deviation at 100 s of the
# paper's cube (integrating estimator) and of the decoupled `face12` design (tensor estimator)
# over the cube's half-size, for three noise levels. Run: `python python/examples/trade_study.py`
# (needs matplotlib; writes `trade_study.png`).

# %%
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import gfins

# %%
designs = {}
for array in ["cube", "face12"]:
    designs[array] = gfins.sweep(
        {
            "model": "lf",
            "array": array,
            "axes": {
                "noise_scale": [0.1, 1.0, 10.0],
                "half_size_m": {"from": 0.05, "to": 1.0, "points": 40, "spacing": "log"},
            },
            "outputs": {"tau_s": [100.0]},
        }
    )

# %%
fig, ax = plt.subplots(figsize=(7, 4.5))
colors = {0.1: "tab:blue", 1.0: "tab:red", 10.0: "black"}
for array, style in [("cube", "-"), ("face12", "--")]:
    t = designs[array]
    for k, c in colors.items():
        sel = t["noise_scale"] == k
        ax.loglog(
            t["half_size_m"][sel],
            t["linear_acceleration_adev_x_tau_100s"][sel],
            style,
            color=c,
            label=f"{array}, noise x{k:g}",
        )
ax.set_xlabel("half-size ℓ (m)")
ax.set_ylabel("linear acceleration ADEV at 100 s (m/s²)")
ax.set_title("LF GF-INS: the cube's leakage against the decoupled face12 design")
ax.grid(True, which="both", alpha=0.3)
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig("trade_study.png", dpi=120)
print("wrote trade_study.png")
