-- demlab.quasistatic: the loading velocity of a quasi-static test (§4.3) and
-- the certificate that a run was quasi-static.
--
-- Velocity: V = κ σ / √(ρ K) (eq. 67 with σc, K_nc for compression; eq. 68
-- with σt, K_nt for tension), κ ≪ 1; the same as V = ζ √(K/ρ) with
-- ζ = κ σ / K (eq. 69–72). K must be a modulus [Pa]: in 2D the per-unit-
-- thickness stiffness already is (N/m²); in 3D K is in N/m and K/R̄ is used.
-- Then V has units √(Pa² / (kg/m³ · Pa)) = m/s. ρ is the density the
-- particles carry (their mean, demlab.density.of).
-- The P-wave speed (eq. 73, read as C_p = √(E(1−ν)/(ρ(1+ν)(1−2ν))); the scan
-- repeats (1−ν) in the denominator) is printed for comparison (V ≪ C_p), and
-- so are the expected test duration T = Δ_max / (2V) (eq. 75, both loading
-- boundaries move at V) and the duration scale t = √(m/K_global) of eq. 85
-- (m the specimen's mass, K_global = E A / L its axial stiffness), about one
-- wave transit; T / t is how many transits the test lasts.
--
-- Certificate (eq. 64: |σ_num − σ_static| ≪ σ_failure): the unbalanced-force
-- ratio during loading up to the peak, and optionally a rerun at V/2 whose
-- peak must agree with the one at V within a stated tolerance.
local util = require "demlab.util"
local materials = require "demlab.materials"
local density = require "demlab.density"

local Q = {}

Q.defaults = {
  mode = "compression",   -- or "tension"
  kappa = 0.005,          -- κ of eq. 67–68 (the V/2 rerun agrees within 2 % at this value)
  length = 0,             -- distance between the loading boundaries [m]
  area = 0,               -- cross-section [m²] (2D: width × thickness)
  strain_expected = 0,    -- strain at the end of the test (for the duration); 0: 3 σ/E
  strength_scale = 1,     -- the specimen's expected strength over the material's target σ (lab.parameters)
  verbose = true,
}

function Q.velocity(spec, opts)
  local o = util.options("quasistatic.velocity", Q.defaults, opts)
  local macro, m = spec.material.macro, spec.micro
  local tension = o.mode == "tension"
  if o.mode ~= "compression" and o.mode ~= "tension" then
    error("quasistatic.velocity: mode = '" .. tostring(o.mode) .. "', expected 'compression' or 'tension'", 2)
  end
  local rho = density.of(spec)
  local roles = materials.roles(spec.material)
  local kn = m[roles.normal_stiffness]
  local k_micro = tension and (m[roles.tension_stiffness] or kn) or kn
  local E = tension and macro.E_tension or macro.E
  local sigma = (tension and macro.sigma_t or macro.sigma_c) * o.strength_scale
  local K
  if k_micro then
    K = materials.modulus(k_micro, spec.dim, spec.r_mean)
  else
    K = E  -- laws without K_n: the macro modulus stands in
  end
  local r = {}
  r.K = K
  r.sigma = sigma
  r.kappa = o.kappa
  r.V = o.kappa * sigma / math.sqrt(rho * K)                      -- eq. 67 / 68
  r.zeta = o.kappa * sigma / K                                    -- eq. 70 / 72
  r.V_check = r.zeta * math.sqrt(K / rho)                         -- eq. 69 / 71
  local nu = macro.nu
  r.c_p = math.sqrt(E * (1 - nu) / (rho * (1 + nu) * (1 - 2 * nu)))  -- eq. 73
  r.alpha = r.c_p / math.sqrt(K / rho)
  r.strain_expected = o.strain_expected > 0 and o.strain_expected or 3 * sigma / E
  local L = o.length
  r.displacement = r.strain_expected * L                          -- Δ_max = ε a (eq. 78)
  r.duration = r.displacement / (2 * r.V)                         -- eq. 75, two boundaries
  local mass = rho * spec.solid * (spec.dim == 2 and spec.thickness or 1)  -- eq. 79
  local E_plane = spec.dim == 2 and E / (1 - nu * nu) or E
  r.K_global = o.area > 0 and L > 0 and E_plane * o.area / L or 0 / 0
  r.t85 = math.sqrt(mass / r.K_global)                            -- eq. 85
  r.transits = r.duration / r.t85
  local dt = spec.sim:time_step()
  r.steps_expected = r.duration / dt
  if o.verbose then
    util.say("quasi-static", "%s: V = kappa sigma / sqrt(rho K) = %.3g x %s / sqrt(%g kg/m3 x %s) = %.4g m/s (each boundary)",
      o.mode, o.kappa, util.si(sigma, "Pa"), rho, util.si(K, "Pa"), r.V)
    util.say("quasi-static", "zeta = kappa sigma / K = %.4g; P-wave speed C_p = %.1f m/s (alpha = %.3f); V / C_p = %.3g",
      r.zeta, r.c_p, r.alpha, r.V / r.c_p)
    util.say("quasi-static", "expected: strain %.3g over L = %s -> duration T = %.4g s (eq. 75), " ..
      "t = sqrt(m/K) = %.4g s (eq. 85), T/t = %.1f transits, about %.0f steps of %.3g s",
      r.strain_expected, util.si(L, "m"), r.duration, r.t85, r.transits, r.steps_expected, dt)
  end
  local prefix = tension and "qs_tension_" or "qs_"
  for k, v in pairs{V = r.V, kappa = r.kappa, zeta = r.zeta, c_p = r.c_p, K = r.K, duration = r.duration,
    t85 = r.t85} do
    demlab.meta(prefix .. k, v)
  end
  return r
end

Q.certificate_defaults = {
  unbalanced = 0.05,   -- mean unbalanced-force ratio up to the peak must stay below this
}

-- The certificate's window: the mean and the largest unbalanced-force ratio
-- over the loaded rows (|load| >= 10 % of the peak) up to the peak row;
-- before that the contact forces are near zero and the ratio means nothing.
-- load, unbalanced: the rows' load (stress or force) and ratio; peak: |load| at the peak.
function Q.unbalanced_window(load, unbalanced, peak_row, peak)
  local sum, largest, n = 0.0, 0.0, 0
  for k = 1, peak_row do
    if math.abs(load[k]) >= 0.1 * peak then
      sum, largest, n = sum + unbalanced[k], math.max(largest, unbalanced[k]), n + 1
    end
  end
  return n > 0 and sum / n or 0 / 0, largest
end

-- The certificate from the unbalanced-force ratio of a loading result
-- (demlab.uniaxial.load). Returns {ok, mean, max, threshold}.
function Q.certify(result, opts)
  local o = util.options("quasistatic.certify", Q.certificate_defaults, opts)
  local ok = result.unbalanced_mean < o.unbalanced
  util.say("quasi-static", "certificate: unbalanced-force ratio up to the peak: mean %.3g, max %.3g (threshold %.3g on the mean): %s",
    result.unbalanced_mean, result.unbalanced_max, o.unbalanced, ok and "pass" or "FAIL")
  demlab.meta("qs_unbalanced_mean", result.unbalanced_mean)
  demlab.meta("qs_unbalanced_max", result.unbalanced_max)
  demlab.meta("qs_unbalanced_ok", ok)
  return {ok = ok, mean = result.unbalanced_mean, max = result.unbalanced_max, threshold = o.unbalanced}
end

-- Compares the peaks of a run at V and one at V/2: |σ_V − σ_V/2| / |σ_V/2| ≤ tolerance.
function Q.compare_half(full, half, tolerance)
  local diff = math.abs(full.peak - half.peak) / math.abs(half.peak)
  local ok = diff <= tolerance
  util.say("quasi-static", "rerun at V/2: peak %s at V, %s at V/2, difference %.2f %% (tolerance %.1f %%): %s",
    util.si(full.peak, "Pa"), util.si(half.peak, "Pa"), 100 * diff, 100 * tolerance, ok and "pass" or "FAIL")
  demlab.meta("qs_half_peak", half.peak)
  demlab.meta("qs_half_peak_strain", half.peak_strain)
  demlab.meta("qs_half_difference", diff)
  demlab.meta("qs_half_tolerance", tolerance)
  demlab.meta("qs_half_ok", ok)
  return {ok = ok, difference = diff, tolerance = tolerance}
end

return Q
