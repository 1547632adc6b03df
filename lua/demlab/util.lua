-- demlab.util: small helpers shared by the protocol library.
local util = {}

-- A unit vector along axis a (1-based) in dim dimensions, scaled by s.
function util.axis_vec(dim, a, s)
  local v = {}
  for c = 1, dim do v[c] = (c == a) and (s or 1.0) or 0.0 end
  return v
end

function util.zero(dim)
  return util.axis_vec(dim, 0, 0)
end

function util.mean(t, i0, i1)
  i0, i1 = i0 or 1, i1 or #t
  local s, n = 0.0, 0
  for i = i0, i1 do s, n = s + t[i], n + 1 end
  return n > 0 and s / n or 0 / 0
end

function util.clamp(x, lo, hi)
  if x < lo then return lo elseif x > hi then return hi end
  return x
end

-- Copies a table one level deep.
function util.copy(t)
  local o = {}
  for k, v in pairs(t) do o[k] = v end
  return o
end

-- Merges option tables: defaults first, then each given table; rejects keys
-- that are not in defaults (a typo is an error, not a silently ignored option).
function util.options(name, defaults, given, level)
  local out = util.copy(defaults)
  for k, v in pairs(given or {}) do
    if defaults[k] == nil and v ~= nil then
      local known = {}
      for key in pairs(defaults) do known[#known + 1] = key end
      table.sort(known)
      error(string.format("%s: unknown option '%s' (known: %s)", name, tostring(k), table.concat(known, ", ")),
        (level or 2) + 1)
    end
    out[k] = v
  end
  return out
end

-- A "nil" default for util.options: present in the defaults, nil in the result.
util.NONE = setmetatable({}, {__tostring = function() return "none" end})
function util.value(v)
  if v == util.NONE then return nil end
  return v
end

-- Engineering notation with a unit: util.si(2.5e7, "Pa") -> "25 MPa".
function util.si(x, unit)
  if x ~= x then return "nan " .. (unit or "") end
  local prefixes = {{1e9, "G"}, {1e6, "M"}, {1e3, "k"}, {1, ""}, {1e-3, "m"}, {1e-6, "µ"}, {1e-9, "n"}}
  local a = math.abs(x)
  if a == 0 then return "0 " .. (unit or "") end
  for _, p in ipairs(prefixes) do
    if a >= p[1] then return string.format("%.4g %s%s", x / p[1], p[2], unit or "") end
  end
  return string.format("%.4g %s", x, unit or "")
end

-- Prints a report line, prefixed with the module name.
function util.say(who, fmt, ...)
  print(string.format("[%s] " .. fmt, who, ...))  -- print flushes; no io library in the sandbox
end

return util
