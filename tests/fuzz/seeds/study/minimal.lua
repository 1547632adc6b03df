return { protocols = { compression = 'p.lua' }, vary = { kt_knc = {0.1, 1.0} }, method = 'lhs', samples = 4, seed = 1 }
