out_dir: plans
end_after_s: 1.5
