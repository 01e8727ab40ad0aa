"""Human-like contact generation: the contact CVAE (docs/design.md, "The method").

Modules, one concept each:

- :mod:`.definition`  ContactOpt's capsule contact of a posed hand on object points
  (:func:`contact_from_hand_points`), shared with the human-grasp synthesis;
- :mod:`.config`      the frozen configuration (model / train / eval) and the model hash;
- :mod:`.pointnet2`   PointNet++ per-point features F^o (pure torch);
- :mod:`.model`       the CVAE: encoders q(z_c|C,O), q(z_p|P,C,O), decoders D_c, D_p, loss;
- :mod:`.data`        human contact files -> training tensors, held-out split, data hash;
- :mod:`.train`       ``cedex contact train`` (log, loss curves, held-out evaluation);
- :mod:`.checkpoint`  checkpoint contents, the shipped default, loading checks;
- :mod:`.sample`      ``cedex contact sample`` -> ``results/contacts/{object}.h5``;
- :mod:`.evaluate`    reconstruction vs constant-mean baseline, diversity, part coherence;
- :mod:`.synthetic`   constructed test data (primitives touched by capsule patches).

The training data format is :mod:`cedex.io.human_contacts` (docs/human_contact_format.md).
"""

from .definition import ContactDefinition, contact_from_hand_points

__all__ = ["ContactDefinition", "contact_from_hand_points"]
