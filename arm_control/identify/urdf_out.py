"""The URDF of the arm with identified parameters: its links' inertials, its joints' friction."""

import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

from ..model.urdf_xml import local_tag


def _child(element, tag):
    """Give the child of `element` with `tag`, made if there is none."""
    found = next((c for c in element if local_tag(c.tag) == tag), None)
    return ET.SubElement(element, tag) if found is None else found


def identified_urdf(text, model, theta):
    """
    Write the URDF with the standard parameters theta in place of its own.

    Each moving link gets the inertial of its body (the links fixed to it, which Pinocchio
    merges into it, lose theirs: the body's inertial holds them), its centre of mass as the
    origin (rpy 0) and the inertia about it; each joint `<dynamics damping friction>`, and
    each mimic joint none (0: the friction identified on the joint it follows holds its
    share). The rest of the URDF (visuals, limits, comments aside) stays as it was.

    Parameters
    ----------
    text : str
        The URDF the model was built from.
    model : urdf.UrdfModel
        Its model.
    theta : array_like, shape (10 links + 2 n,)
        Standard parameters (`regressor.standard_parameters`' order), physically consistent.

    Returns
    -------
    str
        The URDF.

    """
    theta, n, bodies = np.asarray(theta, float), model.n, len(model.link_names)
    root = ET.fromstring(text)
    links = {c.get('name'): c for c in root if local_tag(c.tag) == 'link'}
    joints = {c.get('name'): c for c in root if local_tag(c.tag) == 'joint'}
    for i, moved in enumerate(model.moved_links):
        body = pin.Inertia.FromDynamicParameters(theta[10 * i:10 * i + 10])
        for name in moved[1:]:
            for inertial in [c for c in links[name] if local_tag(c.tag) == 'inertial']:
                links[name].remove(inertial)
        inertial = _child(links[moved[0]], 'inertial')
        for c in list(inertial):
            inertial.remove(c)
        ET.SubElement(inertial, 'origin', xyz=' '.join(repr(float(v)) for v in body.lever),
                      rpy='0 0 0')
        ET.SubElement(inertial, 'mass', value=repr(float(body.mass)))
        inertia = body.inertia
        ET.SubElement(inertial, 'inertia', **{
            key: repr(float(inertia[a, b])) for key, (a, b) in (
                ('ixx', (0, 0)), ('ixy', (0, 1)), ('ixz', (0, 2)), ('iyy', (1, 1)),
                ('iyz', (1, 2)), ('izz', (2, 2)))})
    for i, name in enumerate(model.joint_names):
        dynamics = _child(joints[name], 'dynamics')
        dynamics.set('damping', repr(float(theta[10 * bodies + i])))
        dynamics.set('friction', repr(float(theta[10 * bodies + n + i])))
    for name, *_ in model.mimic:
        dynamics = _child(joints[name], 'dynamics')
        dynamics.set('damping', '0.0')
        dynamics.set('friction', '0.0')
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding='unicode') + '\n'
