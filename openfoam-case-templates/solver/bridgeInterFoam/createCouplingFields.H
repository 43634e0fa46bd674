/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox
   \\    /   O peration     |
    \\  /    A nd           | www.openfoam.com
     \\/     M anipulation  |
-------------------------------------------------------------------------------
    Copyright (C) 2011-2017 OpenFOAM Foundation
    Modified for the bridge project (locally averaged CFD-DEM equations,
    FIFO coupling): derived from interFoam of OpenFOAM v1912.
-------------------------------------------------------------------------------
License
    This file is part of OpenFOAM.

    OpenFOAM is free software: you can redistribute it and/or modify it
    under the terms of the GNU General Public License as published by
    the Free Software Foundation, either version 3 of the License, or
    (at your option) any later version.

    OpenFOAM is distributed in the hope that it will be useful, but WITHOUT
    ANY WARRANTY; without even the implied warranty of MERCHANTABILITY or
    FITNESS FOR A PARTICULAR PURPOSE.  See the GNU General Public License
    for more details.

    You should have received a copy of the GNU General Public License
    along with OpenFOAM.  If not, see <http://www.gnu.org/licenses/>.

Description
    Coupling-dependent fields created after the initial void fraction is
    known: eps*rho (with an old-time level for ddt(eps*rho, U)), the face
    void fraction, the eps-weighted (superficial) face flux phiEps = epsf*phi,
    the mass flux and the MULES alpha fluxes of interFoam.

\*---------------------------------------------------------------------------*/

// Keep the old-time level of eps: the coupling step writes the new eps after
// ++runTime, which stores the previous values as eps.oldTime().
voidfraction.oldTime();

volScalarField rhoEps
(
    IOobject
    (
        "rhoEps",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::NO_WRITE
    ),
    voidfraction*rho
);
rhoEps.oldTime();

surfaceScalarField epsf
(
    IOobject
    (
        "voidfractionf",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::NO_WRITE
    ),
    fvc::interpolate(voidfraction)
);

// Superficial (eps-weighted) volumetric face flux; div(phiEps) + ddt(eps) = 0
surfaceScalarField phiEps
(
    IOobject
    (
        "phiEps",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::NO_WRITE
    ),
    epsf*phi
);

// Mass flux (eps-weighted)
surfaceScalarField rhoPhi
(
    IOobject
    (
        "rhoPhi",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::NO_WRITE
    ),
    fvc::interpolate(rho)*phiEps
);

// Face force of the part of the fluid weight carried by the particles
// (-grad(p) + eps*rho*g = -grad(p_rgh) - gh*grad(rho) - (1 - eps)*rho*g),
// as a face flux of force: F_f & S_f
surfaceScalarField epsBuoy
(
    IOobject
    (
        "epsBuoy",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::NO_WRITE
    ),
    -(1.0 - epsf)*fvc::interpolate(rho)*(g & mesh.Sf())
);

// Face flux of the explicit force density, fExp_f & S_f
surfaceScalarField fExpf
(
    IOobject
    (
        "fExpf",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::NO_WRITE
    ),
    fvc::flux(fExp)
);

// MULES alpha flux from the previous time step (as interFoam)
IOobject alphaPhi10Header
(
    IOobject::groupName("alphaPhi0", alpha1.group()),
    runTime.timeName(),
    mesh,
    IOobject::READ_IF_PRESENT,
    IOobject::AUTO_WRITE
);

surfaceScalarField alphaPhi10
(
    alphaPhi10Header,
    phiEps*fvc::interpolate(alpha1)
);

// MULES compression correction of the previous iteration
tmp<surfaceScalarField> talphaPhi1Corr0;

// Continuity error of the eps-weighted flux, (1/s); the alpha equation
// subtracts alpha*contErr so that alpha = const stays a solution while eps
// changes (switch: PIMPLE/voidfractionContinuityCorrection, default yes)
volScalarField::Internal alphaSp
(
    IOobject
    (
        "alphaSp",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::NO_WRITE
    ),
    mesh,
    dimensionedScalar(dimless/dimTime, Zero)
);
