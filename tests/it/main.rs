mod paper_map;
