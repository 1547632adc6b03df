-- demlab.snapshots: which particle snapshots a loading test keeps, so that
-- they spread over the test as it ran (demlab.uniaxial, demlab.brazilian).
local Sn = {}

-- n of the indices 1..K, evenly spread (all of them when K <= n).
function Sn.pick_evenly(K, n)
  local out = {}
  if K <= n then
    for k = 1, K do out[k] = k end
    return out
  end
  for j = 1, n do out[j] = math.max(1, math.floor(j * (K + 1) / (n + 1))) end
  return out
end

-- The snapshots of a test. How long the test lasts is only known once it has
-- ended (eq. 75's duration comes from the material's targets, and a test can
-- stop at a twentieth of it), so n > 0 snapshots are taken every `spacing`
-- steps, starting at the record interval; when 2n are held, every other one
-- is dropped (sim:drop_snapshot) and the spacing doubles, and at the end n of
-- them, evenly spread over the test, are kept. At most 2n + 2 snapshots are
-- held at once. n = 0: the start, the peak so far (each new peak replaces the
-- last) and the end. n < 0: none (every call does nothing).
function Sn.plan(sim, n, every)
  if n < 0 then return {start = function() end, row = function() end, finish = function() end} end
  local plan = {held = {}, spacing = every, next = every, peak = nil}
  -- Drops the record's snapshots at the indices in gone (those of held or
  -- the peak), last first; the survivors' indices move down past them.
  local function drop(gone)
    table.sort(gone, function(x, y) return x > y end)
    for _, k in ipairs(gone) do sim:drop_snapshot(k) end
    local function moved(k)
      local below = 0
      for _, g in ipairs(gone) do if g < k then below = below + 1 end end
      return k - below
    end
    local kept, is_gone = {}, {}
    for _, g in ipairs(gone) do is_gone[g] = true end
    for _, h in ipairs(plan.held) do if not is_gone[h] then kept[#kept + 1] = moved(h) end end
    plan.held = kept
    if plan.peak then plan.peak = not is_gone[plan.peak] and moved(plan.peak) or nil end
  end
  function plan.start() sim:snapshot() end
  -- After each record row: taken steps so far, and whether the row is a new peak.
  function plan.row(taken, new_peak)
    if n == 0 then
      if new_peak then
        if plan.peak then drop{plan.peak} end
        plan.peak = sim:snapshot()
      end
      return
    end
    if taken < plan.next then return end
    plan.held[#plan.held + 1] = sim:snapshot()
    plan.next = taken + plan.spacing
    if #plan.held == 2 * n then  -- drop the 1st, 3rd, ...: the rest are twice as far apart
      local gone = {}
      for i = 1, #plan.held, 2 do gone[#gone + 1] = plan.held[i] end
      drop(gone)
      plan.spacing = 2 * plan.spacing
      plan.next = taken + plan.spacing
    end
  end
  -- After the last row: n of the held ones, evenly spread, then the end.
  function plan.finish(last_row_is_peak)
    if n > 0 then
      local chosen, gone = {}, {}
      for _, j in ipairs(Sn.pick_evenly(#plan.held, n)) do chosen[j] = true end
      for j, h in ipairs(plan.held) do if not chosen[j] then gone[#gone + 1] = h end end
      drop(gone)
    elseif plan.peak and last_row_is_peak then
      drop{plan.peak}  -- the end shows the same state
    end
    sim:snapshot()
  end
  return plan
end

return Sn
