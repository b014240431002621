wcs_hcs: {translation: [0, 0, 0], rotation: [.nan, 0, 0, 0, 1, 0, 0, 0, 1]}
